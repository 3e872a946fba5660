# Writes the man page and the shell completions that `strata docs` generates from the command
# definitions into OUT (share/man/man1, share/bash-completion/completions, share/zsh/site-functions),
# for `make install` (CMakeLists.txt). Run after every link of STRATA.
foreach(entry "man;man/man1/strata.1" "bash;bash-completion/completions/strata"
              "zsh;zsh/site-functions/_strata")
  list(GET entry 0 kind)
  list(GET entry 1 path)
  get_filename_component(dir "${OUT}/${path}" DIRECTORY)
  file(MAKE_DIRECTORY "${dir}")
  execute_process(COMMAND "${STRATA}" docs ${kind} OUTPUT_FILE "${OUT}/${path}" RESULT_VARIABLE failed)
  if(failed)
    message(FATAL_ERROR "strata docs ${kind} failed")
  endif()
endforeach()
