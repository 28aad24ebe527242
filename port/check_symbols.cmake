# Portability check of the cores on the target, from arm-none-eabi-nm output.
#
#   cmake -DNM=arm-none-eabi-nm -DIMAGES="a.elf;..." -DARCHIVES="libx.a;..."
#         [-DEXPECT="malloc;printf;..."] -P check_symbols.cmake
#
# IMAGES (linked with --gc-sections: exactly the code a drone would carry)
# must neither define nor reference any forbidden symbol: dynamic memory
# (malloc, free, calloc, realloc and their newlib _r forms, _sbrk), the
# printf/scanf families, stdio (FILE streams, fopen, fwrite, puts, ...) and
# the newlib system-call layer (_write, _read, _open, ...).
# ARCHIVES (the cores' static libraries, every function, used or not):
#   - no forbidden symbol, defined or undefined;
#   - every undefined symbol on an allowlist (string.h copies, the few libm
#     functions the cores call, libgcc's __aeabi_* helpers);
#   - no writable static data (nm types d D b B C G S): no globals, no
#     function-level statics.
# Without EXPECT the check passes iff nothing is found. With EXPECT (the
# negative test) it passes iff every listed symbol was flagged, proving the
# parser reads real nm output and would catch a regression.
cmake_minimum_required(VERSION 3.20)

if(NOT NM)
  message(FATAL_ERROR "NM (arm-none-eabi-nm) not given")
endif()

# Forbidden names, as regular expressions on the whole symbol.
set(FORBIDDEN
  # dynamic memory
  "_?(malloc|free|calloc|realloc|reallocf|reallocarray|memalign|valloc|pvalloc|aligned_alloc|posix_memalign|mallinfo|malloc_usable_size)(_r)?"
  "__malloc_.*" "_?_?sbrk(_r)?" "_?brk" "__heap_start" "end" "_end"
  # printf / scanf families (newlib: printf, iprintf, _printf_r, _svfprintf_r, ...)
  "_?_?[a-z]*printf(_r)?" "_?_?[a-z]*scanf(_r)?"
  # stdio streams
  "_?(fopen|fdopen|freopen|fclose|fread|fwrite|fflush|fseek|fseeko|ftell|ftello|rewind|fgetc|fgets|fputc|fputs|getc|getchar|gets|putc|putchar|puts|ungetc|setvbuf|setbuf|perror|tmpfile|remove|rename)(_r)?"
  "__sfp.*" "__sinit.*" "__s(read|write|seek|close|flush_r|refill_r|makebuf_r|wsetup_r|fvwrite_r)" "__sglue" "_?_?std(in|out|err)(_r)?"
  "__swbuf_r" "__srget_r" "_fwalk.*" "_printf_.*" "__s[a-z]*puts_r"
  # newlib's system-call layer (libnosys / a board's syscalls)
  "_(write|read|open|close|lseek|fstat|stat|isatty|kill|getpid|exit|link|unlink|times|gettimeofday|fork|execve|wait)(_r)?"
  # process control that drags in the above
  "exit" "abort" "atexit" "__register_exitproc" "raise" "signal"
)

# What the cores may reference from outside themselves.
set(ALLOWED_UNDEFINED
  "memset" "memcpy" "memmove" "memcmp"
  # libm: none for the agent core (its power-of-two scaling is its own);
  # the simulator's tan/floor (world set-up only): floor is exact, tan only
  # feeds a floor() with a 1e-9 margin; fabs is exact
  "fabs" "floor" "tan"
  # libgcc: soft-float double, 64-bit integer helpers, bit counts
  "__aeabi_[a-z0-9]+" "__(adddf3|subdf3|muldf3|divdf3|eqdf2|nedf2|ltdf2|ledf2|gtdf2|gedf2|unorddf2|fixdfsi|fixunsdfsi|floatsidf|floatunsidf|floatdidf|floatundidf|extendsfdf2|truncdfsf2)"
  "__(popcount|clz|ctz|ffs|parity)[sd]i2"
)

# Tolerated in an image, but reported: newlib's errno and its reentrancy
# structure (about 1 KB of .data), which a libm function that sets errno
# would pull in. Not heap, not stdio; see docs/porting.md.
set(NOTED
  "__errno" "_impure_ptr" "impure_data" "_global_impure_ptr"
)

set(found "")
set(problems 0)

function(matches_any name list out)
  foreach(re IN LISTS ${list})
    if(name MATCHES "^(${re})$")
      set(${out} 1 PARENT_SCOPE)
      return()
    endif()
  endforeach()
  set(${out} 0 PARENT_SCOPE)
endfunction()

# Runs nm -P -A FILE: "FILE[member]: NAME TYPE [VALUE [SIZE]]" per symbol.
function(nm_lines file out)
  execute_process(COMMAND ${NM} -P -A ${file}
                  OUTPUT_VARIABLE txt ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} ${file} failed (${rc}): ${err}")
  endif()
  string(REPLACE ";" "\\;" txt "${txt}")
  string(REPLACE "\n" ";" lines "${txt}")
  set(parsed "")
  set(count 0)
  foreach(line IN LISTS lines)
    if(line STREQUAL "")
      continue()
    endif()
    if(NOT line MATCHES "^(.+): ([^ ]+) ([A-Za-z?-]) ?(.*)$")
      message(FATAL_ERROR "unexpected nm output line: '${line}'")
    endif()
    list(APPEND parsed "${CMAKE_MATCH_1}|${CMAKE_MATCH_2}|${CMAKE_MATCH_3}")
    math(EXPR count "${count} + 1")
  endforeach()
  if(count EQUAL 0)
    message(FATAL_ERROR "${NM} printed no symbol for ${file}: nothing was checked")
  endif()
  set(${out} "${parsed}" PARENT_SCOPE)
endfunction()

macro(flag where name why)
  if(NOT quiet)
    message(STATUS "VIOLATION ${where}: ${name}: ${why}")
  endif()
  list(APPEND found "${name}")
  math(EXPR problems "${problems} + 1")
endmacro()

set(total 0)
set(quiet 0)
if(DEFINED EXPECT)
  set(quiet 1) # the negative test lists only what it expected
endif()
set(noted "")

foreach(img IN LISTS IMAGES)
  nm_lines(${img} syms)
  list(LENGTH syms n)
  math(EXPR total "${total} + ${n}")
  message(STATUS "image ${img}: ${n} symbols")
  foreach(s IN LISTS syms)
    string(REPLACE "|" ";" f "${s}")
    list(GET f 0 where)
    list(GET f 1 name)
    matches_any("${name}" FORBIDDEN bad)
    matches_any("${name}" NOTED note)
    if(bad)
      flag("${where}" "${name}" "forbidden on the target (dynamic memory, stdio or system calls)")
    elseif(note)
      list(APPEND noted "${name}")
    endif()
  endforeach()
endforeach()
if(noted AND NOT quiet)
  list(REMOVE_DUPLICATES noted)
  message(STATUS "NOTE: images contain newlib's errno state (${noted}): something in libc or libm sets errno "
                 "on overflow/underflow; about 1 KB of .data, no heap, no stdio")
endif()

# Symbols the archives define: references between the cores are internal.
set(defined "")
foreach(lib IN LISTS ARCHIVES)
  nm_lines(${lib} syms)
  foreach(s IN LISTS syms)
    string(REPLACE "|" ";" f "${s}")
    list(GET f 1 name)
    list(GET f 2 type)
    if(NOT type STREQUAL "U")
      list(APPEND defined "${name}")
    endif()
  endforeach()
endforeach()

foreach(lib IN LISTS ARCHIVES)
  nm_lines(${lib} syms)
  list(LENGTH syms n)
  math(EXPR total "${total} + ${n}")
  message(STATUS "archive ${lib}: ${n} symbols")
  foreach(s IN LISTS syms)
    string(REPLACE "|" ";" f "${s}")
    list(GET f 0 where)
    list(GET f 1 name)
    list(GET f 2 type)
    matches_any("${name}" FORBIDDEN bad)
    if(bad)
      flag("${where}" "${name}" "forbidden in a portable core")
    elseif(type STREQUAL "U")
      list(FIND defined "${name}" internal)
      if(internal GREATER_EQUAL 0)
        continue()
      endif()
      matches_any("${name}" ALLOWED_UNDEFINED ok)
      if(NOT ok)
        flag("${where}" "${name}" "external reference not on the cores' allowlist")
      endif()
    elseif(type MATCHES "^[dDbBCGS]$")
      flag("${where}" "${name}" "writable static data (type ${type}): the cores keep no globals")
    endif()
  endforeach()
endforeach()

if(DEFINED EXPECT)
  set(missing "")
  foreach(e IN LISTS EXPECT)
    list(FIND found "${e}" at)
    if(at LESS 0)
      list(APPEND missing "${e}")
    endif()
  endforeach()
  if(missing)
    message(FATAL_ERROR "negative check: expected violations not detected: ${missing}")
  endif()
  foreach(e IN LISTS EXPECT)
    message(STATUS "negative check: detected ${e}")
  endforeach()
  message(STATUS "negative check: all of '${EXPECT}' detected (${problems} violations in ${total} symbols)")
  return()
endif()

if(problems GREATER 0)
  message(FATAL_ERROR "${problems} portability violation(s) in ${total} symbols (see above)")
endif()
message(STATUS "portable: ${total} symbols checked, no dynamic memory, stdio, system calls or writable globals")
