// LD_PRELOAD shim for tools/run sanitize: dlclose does nothing, so every
// shared library stays mapped until the process exits.
//
// Open MPI loads its components (mca_*.so) and PMIx its plugins with
// dlopen and unloads them in MPI_Finalize. Memory that a component still
// points to from its own globals then looks leaked to LeakSanitizer (the
// globals are gone), and the allocation stacks name an "<unknown module>",
// so tools/lsan.supp cannot match them: every program that calls
// MPI_InitFinalize ended in a LeakSanitizer report of ~3,300 allocations
// that are not lamella's. CMake builds it (lamella_keep_loaded) without
// the sanitizers: it is also loaded into the shells the tests run.
extern "C" int dlclose(void *) { return 0; }
