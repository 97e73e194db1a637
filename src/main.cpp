// pfsinter: all behaviour lives in the library; see run.hpp.
#include "pfsinter/run.hpp"

int main(int argc, char** argv) { return pfs::run_pfsinter(argc, argv); }
