# ILP_SANITIZE=ON builds everything with ASan + UBSan (a CI job runs the whole suite this way).
if(ILP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
