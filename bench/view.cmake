# gf-view's benchmark is bench/run-view.sh: it drives the commands themselves
# (frames per second against PSNR), so there is no program to build here;
# bench_view only makes sure the commands it runs are built.
add_custom_target(bench_view)
foreach(_t gf-view gf-param gf-gimage gf-field gf-pack)
  if(TARGET ${_t})
    add_dependencies(bench_view ${_t})
  endif()
endforeach()
