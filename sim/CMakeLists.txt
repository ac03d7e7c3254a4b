add_library(msfam_sim INTERFACE)
add_library(msfam::sim ALIAS msfam_sim)
