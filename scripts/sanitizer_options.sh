# The sanitizers' run-time options that scripts/sanitize.sh and scripts/fuzz.sh share; sourced, with $root set.
# allocator_may_return_null=1: a C library's malloc of an impossible size (HDF5 trusting a corrupt size field asks
# for exabytes) returns NULL, as glibc's does in a normal build, and the library reports the error; a `new` that
# fails in our code still stops the program. The suppressions hold only third-party findings, each with its reason.
supp="$root/tests/sanitize"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1:suppressions=$supp/asan.supp"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
