// A shared library that is no nomoto plugin.
extern "C" int something_else() { return 42; }
