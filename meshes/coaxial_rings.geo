// Two coaxial rings of radius R at separation d = R (z = -d/2, +d/2), and
// the cylinder between them as the initial film; relaxed by normal motion
// it becomes a catenoid r(z) = a cosh(z/a), R = a cosh(d/2a). Other
// separations: stretch it in z with Mesh/Displacement = 0; 0; k*z.
//   physical curves: 1 the lower ring, 2 the upper ring.
If (!Exists(lc))
  lc = 0.004;
EndIf
R = 0.05;
d = 0.05;

Point(1) = {0, 0, -d / 2, lc};
For k In {0:3}
  Point(2 + k) = {R * Cos(k * Pi / 2), R * Sin(k * Pi / 2), -d / 2, lc};
EndFor
For k In {0:3}
  Circle(1 + k) = {2 + k, 1, 2 + (k + 1) % 4};
EndFor
film[] = Extrude {0, 0, d} { Curve{1:4}; };
// Extrude returns for each curve: its top copy, then the surface.
Physical Curve(1) = {1:4};
Physical Curve(2) = {film[0], film[4], film[8], film[12]};
