# msfam::markov — placeholder until the library lands (see the open issue for markov/).
add_library(msfam_markov INTERFACE)
add_library(msfam::markov ALIAS msfam_markov)
