// A vertical 10 cm square soap film on a wire frame (paper Fig. 6).
// The film lies in the x-z plane, z up. Each side of the frame is its own
// physical curve, so a scene can treat the wires differently:
//   1 bottom, 2 right, 3 top, 4 left.
// Mesh size: lc (override with gmsh -setnumber lc 0.002).
If (!Exists(lc))
  lc = 0.004;
EndIf
L = 0.1;

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, 0, L, lc};
Point(4) = {0, 0, L, lc};

Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};

Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Physical Curve(1) = {1};
Physical Curve(2) = {2};
Physical Curve(3) = {3};
Physical Curve(4) = {4};
Physical Surface(1) = {1};
