#include <gtest/gtest.h>
int main0();
TEST(Placeholder, Builds) { SUCCEED(); }
