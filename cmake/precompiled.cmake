# asv_precompile(TARGET HEADER...): HEADER... as TARGET's precompiled header (PRIVATE: nothing of it
# reaches the targets that link TARGET) when ASV_PCH is on. A target of many files that all include
# the same heavy headers (Eigen, CLI11, nlohmann/json) compiles them once instead of per file.
function(asv_precompile target)
  if(ASV_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
