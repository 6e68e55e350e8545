// Three flat 10 cm films on a wire frame meeting at one vertical Plateau
// border (the z axis, z up), 120 degrees apart: a triangular prism of
// wires with the films spanning from its three vertical wires to the
// axis. Structured: each film is n x n squares (two triangles each), so
// Mesh/Global refinements gives 2n, 4n, ... per side.
//   physical curves: 1 the outer vertical wires, 2 the bottom, 3 the top;
//   physical surfaces: 'regions 0 0', open films in air on both sides.
If (!Exists(n))
  n = 8;
EndIf
L = 0.1;

Point(1) = {0, 0, 0};
Point(2) = {0, 0, L};
Line(1) = {1, 2}; // the Plateau border

For k In {0:2}
  a = Pi / 2 + 2 * Pi * k / 3;
  p = newp;
  Point(p) = {L * Cos(a), L * Sin(a), 0};
  Point(p + 1) = {L * Cos(a), L * Sin(a), L};
  l = newl;
  Line(l) = {1, p};         // bottom
  Line(l + 1) = {p, p + 1}; // outer wire
  Line(l + 2) = {p + 1, 2}; // top
  Curve Loop(10 + k) = {l, l + 1, l + 2, -1};
  Plane Surface(10 + k) = {10 + k};
  Transfinite Curve{l, l + 1, l + 2} = n + 1;
  bottom[k] = l;
  outer[k] = l + 1;
  top[k] = l + 2;
EndFor
Transfinite Curve{1} = n + 1;
Transfinite Surface{10, 11, 12};

Physical Curve(1) = {outer[]};
Physical Curve(2) = {bottom[]};
Physical Curve(3) = {top[]};
Physical Surface("regions 0 0") = {10, 11, 12};
