#include <cstdio>
int main() { std::puts("mocapz"); return 0; }
