// The edges of a regular tetrahedron (edge 10 cm) as wires, and the soap
// film they hold: six flat triangles from the edges to the centre, meeting
// three by three along four Plateau borders (centre to corner) that meet
// at the centre at the tetrahedral angle, as Plateau's laws ask. All films
// are open (air on both sides).
//   physical curve 1: the six wires.
If (!Exists(lc))
  lc = 0.006;
EndIf
s = 0.1 / (2 * Sqrt(2));
Point(1) = { s,  s,  s, lc};
Point(2) = { s, -s, -s, lc};
Point(3) = {-s,  s, -s, lc};
Point(4) = {-s, -s,  s, lc};
Point(5) = {0, 0, 0, lc};
Line(1) = {1, 2}; Line(2) = {1, 3}; Line(3) = {1, 4};
Line(4) = {2, 3}; Line(5) = {2, 4}; Line(6) = {3, 4};
For k In {1:4}
  Line(10 + k) = {5, k}; // the Plateau borders
EndFor
Curve Loop(21) = {1, -12, 11};  Plane Surface(21) = {21};
Curve Loop(22) = {2, -13, 11};  Plane Surface(22) = {22};
Curve Loop(23) = {3, -14, 11};  Plane Surface(23) = {23};
Curve Loop(24) = {4, -13, 12};  Plane Surface(24) = {24};
Curve Loop(25) = {5, -14, 12};  Plane Surface(25) = {25};
Curve Loop(26) = {6, -14, 13};  Plane Surface(26) = {26};
Physical Curve(1) = {1:6};
Physical Surface("regions 0 0") = {21:26};
