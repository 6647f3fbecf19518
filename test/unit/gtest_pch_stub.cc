// The holder of the test programs' shared precompiled header (cmake/NetcatchPch.cmake,
// test/unit/CMakeLists.txt netcatch_gtest_pch): compiled with a test program's flags, never run.
int main() { return 0; }
