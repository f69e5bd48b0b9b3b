#pragma once
// Helpers for the intersection tests: they hold in float and in double (rt::real).
#include "catch_compat.hpp"
#include <limits>
#include <optional>
#include <sstream>

#include "rt/student.hpp"

namespace rt::test {

// The tolerance for a t that the slides' formulas compute in a handful of operations: a few
// hundred ulps of real, relative, since float carries about seven digits.
inline Catch::Matchers::Floating::WithinRelMatcher nearT(double expected)
{
    return Catch::Matchers::WithinRel(expected, double(std::numeric_limits<real>::epsilon()) * 512);
}

inline std::string describe(const Ray& r)
{
    std::ostringstream out;
    out.precision(9);
    out << "ray s = (" << r.origin.x << ", " << r.origin.y << ", " << r.origin.z << "), v = (" << r.direction.x
        << ", " << r.direction.y << ", " << r.direction.z << ")";
    return out.str();
}

inline std::string describe(const std::optional<real>& t)
{
    if (!t) return "no hit";
    std::ostringstream out;
    out.precision(9);
    out << "t = " << *t;
    return out.str();
}

}  // namespace rt::test
