// LeakSanitizer (asan preset, detect_leaks=1): Mesa's OSMesa/llvmpipe keeps a few process-wide
// allocations (~2.7 KB over this whole suite) that it never frees at exit. They are Mesa's, not ours:
// every reported stack ends in libOSMesa. Suppress exactly that library, nothing else.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
