#pragma once
// Catch2 for the kit's test files, in either generation: Catch2 3 (Debian 13, Ubuntu 24.04) or
// Catch2 2.13 (Debian 12, Ubuntu 22.04, Gradescope's image). cmake/RtCatch2.cmake finds one and
// says which in RT_CATCH2_MAJOR; without it, the header the compiler can see decides.
//
// The test files are written against Catch2 2's names. Under Catch2 3 this header adds the few
// that 3 renamed: Approx at global scope, the string matcher Contains (3: ContainsSubstring), the
// namespace Catch::Matchers::Floating, and Catch's "using namespace Matchers".
#if !defined(RT_CATCH2_MAJOR)
#if __has_include(<catch2/catch_all.hpp>)
#define RT_CATCH2_MAJOR 3
#else
#define RT_CATCH2_MAJOR 2
#endif
#endif

#if RT_CATCH2_MAJOR >= 3
#include <catch2/catch_all.hpp>

#include <string>

namespace Catch::Matchers {
// Catch2 3's own Contains(x) is the range matcher "holds an element equal to x"; these overloads
// keep Catch2 2's meaning for a string, "holds this substring". They are not templates, so each
// wins over Catch2 3's template for the same argument.
inline StringContainsMatcher Contains(const std::string& text, CaseSensitive cs = CaseSensitive::Yes)
{
    return ContainsSubstring(text, cs);
}
inline StringContainsMatcher Contains(std::string& text, CaseSensitive cs = CaseSensitive::Yes)
{
    return ContainsSubstring(text, cs);
}
inline StringContainsMatcher Contains(std::string&& text, CaseSensitive cs = CaseSensitive::Yes)
{
    return ContainsSubstring(text, cs);
}
inline StringContainsMatcher Contains(const char* text, CaseSensitive cs = CaseSensitive::Yes)
{
    return ContainsSubstring(text, cs);
}
namespace Floating {
using WithinRelMatcher = Matchers::WithinRelMatcher;
using WithinAbsMatcher = Matchers::WithinAbsMatcher;
using WithinUlpsMatcher = Matchers::WithinUlpsMatcher;
}  // namespace Floating
}  // namespace Catch::Matchers

namespace Catch {
using namespace Matchers;
}  // namespace Catch

using Catch::Approx;
#else
#include <catch2/catch.hpp>
#endif
