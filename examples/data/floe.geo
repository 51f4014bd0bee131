// A sea-ice floe about 600 m across with a polygonal hole (a melt pond that has melted
// through), for `floecrack::mesh::gmsh::read_msh`. Lengths in m.
//
// Made with Gmsh 4.15.2 (the `gmsh` wheel from PyPI):
//   gmsh -2 -format msh41 floe.geo -o floe.msh
//   gmsh -2 -format msh41 -bin floe.geo -o floe-binary.msh
//
// The floe is the hexagon P1..P6 minus the pentagon P11..P15. Its boundary patches are the
// physical curves "south" (P1-P2), "north" (P4-P5), "rest" (the other four outer sides) and
// "hole" (the five sides of the hole); the physical surface "ice" selects the triangles.

h = 15; // target element size, m

Point(1) = {0, 0, 0, h};
Point(2) = {350, -60, 0, h};
Point(3) = {600, 120, 0, h};
Point(4) = {560, 420, 0, h};
Point(5) = {250, 560, 0, h};
Point(6) = {-40, 300, 0, h};

Point(11) = {360, 240, 0, h};
Point(12) = {330, 320, 0, h};
Point(13) = {250, 330, 0, h};
Point(14) = {210, 250, 0, h};
Point(15) = {280, 190, 0, h};

Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 5};
Line(5) = {5, 6};
Line(6) = {6, 1};

Line(11) = {11, 12};
Line(12) = {12, 13};
Line(13) = {13, 14};
Line(14) = {14, 15};
Line(15) = {15, 11};

Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Curve Loop(2) = {11, 12, 13, 14, 15};
Plane Surface(1) = {1, 2};

Physical Curve("south") = {1};
Physical Curve("north") = {4};
Physical Curve("rest") = {2, 3, 5, 6};
Physical Curve("hole") = {11, 12, 13, 14, 15};
Physical Surface("ice") = {1};
