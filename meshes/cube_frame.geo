// The edges of a 10 cm cube as wires, with the soap film they hold in the
// configuration that has a small square film in the middle (Plateau's
// cube film): 13 flat films to start, the central square (plane x = 0,
// half-size a), four triangles on the edges along x, four quadrilaterals
// on those along y and four on those along z; 12 Plateau borders (a
// corner to a corner of the square, and the square's edges), three films
// on each, meeting four at each of the square's corners. Normal motion
// relaxes it to the curved equilibrium.
//   physical curve 1: the twelve wires.
If (!Exists(lc))
  lc = 0.006;
EndIf
L = 0.05;  // half the edge
a = 0.015; // half the central square
For i In {0:7}
  sx = 2 * (i % 2) - 1; sy = 2 * (Floor(i / 2) % 2) - 1; sz = 2 * Floor(i / 4) - 1;
  Point(1 + i) = {sx * L, sy * L, sz * L, lc}; // corner i
EndFor
// J(sy, sz) at (0, sy a, sz a): 11 (-,-), 12 (+,-), 13 (-,+), 14 (+,+)
For j In {0:3}
  sy = 2 * (j % 2) - 1; sz = 2 * Floor(j / 2) - 1;
  Point(11 + j) = {0, sy * a, sz * a, lc};
EndFor
// Corner index: 1 + (sx+1)/2 + (sy+1) + 2(sz+1); junction: 11 + (sy+1)/2 + (sz+1).
// Wires along x (y, z fixed), y, z.
Line(1) = {1, 2}; Line(2) = {3, 4}; Line(3) = {5, 6}; Line(4) = {7, 8};
Line(5) = {1, 3}; Line(6) = {2, 4}; Line(7) = {5, 7}; Line(8) = {6, 8};
Line(9) = {1, 5}; Line(10) = {2, 6}; Line(11) = {3, 7}; Line(12) = {4, 8};
// Borders from each corner to its junction (same sy, sz).
Line(21) = {1, 11}; Line(22) = {2, 11}; Line(23) = {3, 12}; Line(24) = {4, 12};
Line(25) = {5, 13}; Line(26) = {6, 13}; Line(27) = {7, 14}; Line(28) = {8, 14};
// The central square's edges: z = -a (31), z = +a (32), y = -a (33), y = +a (34).
Line(31) = {11, 12}; Line(32) = {13, 14}; Line(33) = {11, 13}; Line(34) = {12, 14};
Curve Loop(40) = {31, 34, -32, -33}; Plane Surface(40) = {40}; // the square
// Triangles on the x wires: wire, border at its end, border at its start.
Curve Loop(41) = {1, 22, -21}; Plane Surface(41) = {41};
Curve Loop(42) = {2, 24, -23}; Plane Surface(42) = {42};
Curve Loop(43) = {3, 26, -25}; Plane Surface(43) = {43};
Curve Loop(44) = {4, 28, -27}; Plane Surface(44) = {44};
// Quadrilaterals on the y wires (x = sx L, z = sz L): to the square edge at z = sz a.
Curve Loop(45) = {5, 23, -31, -21}; Plane Surface(45) = {45};
Curve Loop(46) = {6, 24, -31, -22}; Plane Surface(46) = {46};
Curve Loop(47) = {7, 27, -32, -25}; Plane Surface(47) = {47};
Curve Loop(48) = {8, 28, -32, -26}; Plane Surface(48) = {48};
// Quadrilaterals on the z wires (x = sx L, y = sy L): to the square edge at y = sy a.
Curve Loop(49) = {9, 25, -33, -21};  Plane Surface(49) = {49};
Curve Loop(50) = {10, 26, -33, -22}; Plane Surface(50) = {50};
Curve Loop(51) = {11, 27, -34, -23}; Plane Surface(51) = {51};
Curve Loop(52) = {12, 28, -34, -24}; Plane Surface(52) = {52};
Physical Curve(1) = {1:12};
Physical Surface("regions 0 0") = {40:52};
