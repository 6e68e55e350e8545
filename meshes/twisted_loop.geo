// A twisted wire loop, (R cos t, R sin t, A sin 2t): a ring bent into a
// saddle, and the film it holds, spanned by OpenCASCADE's surface filling
// of the loop. Normal motion relaxes it to the minimal surface.
//   physical curve 1: the wire.
SetFactory("OpenCASCADE");
If (!Exists(lc))
  lc = 0.005;
EndIf
R = 0.05;
A = 0.02;
N = 32;
For k In {0:N-1}
  t = 2 * Pi * k / N;
  Point(1 + k) = {R * Cos(t), R * Sin(t), A * Sin(2 * t), lc};
EndFor
Spline(1) = {1:N, 1};
Curve Loop(1) = {1};
Surface(1) = {1};
Physical Curve(1) = {1};
