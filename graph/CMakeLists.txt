# msfam::graph — placeholder until the library lands (see the open issue for graph/).
add_library(msfam_graph INTERFACE)
add_library(msfam::graph ALIAS msfam_graph)
