# check_ring_atomics.cmake: every atomic access and fence of the ring has the order its
# name and its documentation give, on any CPU. x86 runs a relaxed load or fence as if it were
# acquire, so a weakened order in ring_atomic.h passes every run-time test there; this reads
# the sources instead. Three rules:
#   1. each function in ring_atomic.h named ring_<op>_<order>... (acquire, release, relaxed,
#      seqcst) uses memory_order_<order> and no other order, at least once;
#   2. no other file under common/ring/ names a memory order, a fence or an _explicit atomic
#      (ring_guard.c's plain atomics are sequentially consistent), so ring_atomic.h is the
#      only place an order is chosen;
#   3. every call of a ring_atomic.h function in common/ring/ carries a comment on its line
#      or in the comment that ends just before its statement (what it pairs with: the
#      liburing habit);
#   4. a call whose comment says it "pairs with" a release (and names no acquire) is an
#      acquire, and one that pairs with an acquire (naming no release) is not an acquire:
#      so a call site changed to a weaker (or the wrong) function fails too.
# Usage: cmake -DRING=common/ring -P check_ring_atomics.cmake
include(${CMAKE_CURRENT_LIST_DIR}/check_report.cmake)
get_filename_component(RING "${RING}" ABSOLUTE)
set(hdr ${RING}/ring_atomic.h)
if(NOT EXISTS ${hdr})
  message(FATAL_ERROR "no ${hdr}: wrong path?")
endif()

# Rule 1.
file(STRINGS ${hdr} lines)
set(fn "")
set(nfn 0)
foreach(l IN LISTS lines)
  if(l MATCHES "^static inline [^(]*[ *](ring_[a-z0-9_]+)\\(")
    set(fn ${CMAKE_MATCH_1})
    set(orders "")
  elseif(fn AND l MATCHES "^}")
    if(fn MATCHES "_(acquire|release|relaxed|seqcst)")
      set(want ${CMAKE_MATCH_1})
      if(want STREQUAL "seqcst")
        set(want seq_cst)
      endif()
      if(NOT orders)
        check_offence("${hdr}: ${fn} names no memory order (want memory_order_${want})")
      endif()
      foreach(o IN LISTS orders)
        if(NOT o STREQUAL want)
          check_offence("${hdr}: ${fn} uses memory_order_${o}; its name says ${want}")
        endif()
      endforeach()
    else()
      check_offence("${hdr}: ${fn} has no order in its name (_acquire, _release, _relaxed, _seqcst)")
    endif()
    math(EXPR nfn "${nfn} + 1")
    set(fn "")
  elseif(fn)
    string(REGEX MATCHALL "memory_order_[a-z_]+" found "${l}")
    foreach(m IN LISTS found)
      string(REPLACE "memory_order_" "" m ${m})
      list(APPEND orders ${m})
    endforeach()
  endif()
endforeach()
check_inputs(${nfn} 8 "fewer than 8 functions read in ${hdr}: wrong file?")

# Rules 2 and 3.
file(GLOB srcs ${RING}/*.c ${RING}/*.h)
set(ncalls 0)
foreach(f IN LISTS srcs)
  if(f STREQUAL hdr)
    continue()
  endif()
  file(STRINGS ${f} lines)
  set(commented 0) # a comment ended since the last complete statement
  set(ctext "")    # its text
  set(n 0)
  foreach(l IN LISTS lines)
    math(EXPR n "${n} + 1")
    if(l MATCHES "(memory_order_[a-z_]+|atomic_thread_fence|atomic_signal_fence|_explicit[ \t]*\\(|__atomic_|__sync_)")
      check_offence("${f}:${n}: ${CMAKE_MATCH_1} outside ring_atomic.h: ${l}")
    endif()
    if(l MATCHES "ring_(load|store|exchange|cas|fence)_([a-z]+)[0-9]*[ \t]*\\(")
      set(order ${CMAKE_MATCH_2})
      math(EXPR ncalls "${ncalls} + 1")
      if(NOT l MATCHES "/\\*" AND NOT commented)
        check_offence("${f}:${n}: atomic access without a comment saying what it pairs with: ${l}")
      endif()
      set(said "${ctext} ${l}")
      if(said MATCHES "pairs with" AND said MATCHES "release" AND NOT said MATCHES "acquire"
         AND NOT order STREQUAL "acquire")
        check_offence("${f}:${n}: pairs with a release but is ${order}, not acquire: ${l}")
      elseif(said MATCHES "pairs with" AND said MATCHES "acquire" AND NOT said MATCHES "release"
             AND order STREQUAL "acquire")
        check_offence("${f}:${n}: pairs with an acquire but is itself an acquire: ${l}")
      endif()
    endif()
    # a comment of its own (the lines of a block comment end or begin so), or one after code
    # that goes on, counts for the statement after it; the end of a statement ends it
    string(REGEX REPLACE "/\\*.*\\*/[ \t]*$" "" code "${l}")
    if(l MATCHES "^[ \t]*(/\\*|\\*)")
      string(APPEND ctext " ${l}")
      if(l MATCHES "\\*/[ \t]*$")
        set(commented 1)
      endif()
    elseif(code MATCHES "[;{}][ \t]*$")
      set(commented 0)
      set(ctext "")
    elseif(NOT code STREQUAL l)
      set(commented 1) # "if (x) /* why */" before its statement
      string(APPEND ctext " ${l}")
    endif()
  endforeach()
endforeach()
check_inputs(${ncalls} 20 "fewer than 20 atomic accesses found under ${RING}: wrong path?")
check_end("ring atomics offence(s)" "ring atomics: ${nfn} functions with their named order, ${ncalls} commented call sites")
