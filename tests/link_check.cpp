// An empty program linked with the whole archive of one module and that module's declared
// dependencies alone (tests/CMakeLists.txt): a module that uses a module it does not declare
// fails to link.
int main() { return 0; }
