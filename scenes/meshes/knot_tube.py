"""The torus knots of scenes/meshes: a (P,Q) torus knot swept by a tube, written as OBJ.

make_torus_knot.py (the kit's torus_knot.obj) and make_mesh.py (the BVH's meshes by size) both
sweep with write_tube(). The tube is cut into SEGMENTS rings along the knot of SIDES vertices
around it, each ring in a frame around the knot's tangent; neighbouring rings are joined by two
triangles per side. The output is deterministic (fixed formulas, 6 decimals).
"""
import math


def knot(p, q, t):
    """The point at parameter t of the knot that winds p times around the axis of symmetry and q
    times through the hole."""
    r = 2.0 + math.cos(q * t)
    return (r * math.cos(p * t) * 0.5, r * math.sin(p * t) * 0.5, -math.sin(q * t) * 0.5)


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    n = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    return (a[0] / n, a[1] / n, a[2] / n)


def write_tube(out, header, p, q, segments, sides, radius, step):
    """Writes the OBJ: `header` as its first line (a comment), then the vertices and triangles.
    radius(t, a) is the tube's radius at knot parameter t and angle a around it; the tangent is
    the central difference over t +- step."""
    lines = ["# %s\n" % header]

    def flush():
        out.write("".join(lines))
        lines.clear()

    for i in range(segments):
        t = 2 * math.pi * i / segments
        c = knot(p, q, t)
        tangent = norm(sub(knot(p, q, t + step), knot(p, q, t - step)))
        # A frame around the tangent: the direction to the knot's centre line is never parallel to it.
        normal = norm(cross(tangent, cross(c, tangent)))
        binormal = cross(tangent, normal)
        for j in range(sides):
            a = 2 * math.pi * j / sides
            r = radius(t, a)
            ca, sa = math.cos(a) * r, math.sin(a) * r
            lines.append("v %.6f %.6f %.6f\n" % tuple(c[k] + ca * normal[k] + sa * binormal[k] for k in range(3)))
        if len(lines) > 65536:
            flush()
    for i in range(segments):
        row, nxt = i * sides + 1, ((i + 1) % segments) * sides + 1
        for j in range(sides):
            j1 = (j + 1) % sides
            lines.append("f %d %d %d\nf %d %d %d\n" % (row + j, nxt + j, nxt + j1, row + j, nxt + j1, row + j1))
        if len(lines) > 65536:
            flush()
    flush()
