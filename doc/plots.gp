# Draws doc/*.png from the CSV tables in doc/data (written by the test
# programs and the benchmark). Run from the repository root: tools/run plots
set datafile separator ","
set terminal pngcairo size 900,600 font "DejaVu Sans,11"
set logscale xy
set grid
set key top right

set output "doc/convergence_space.png"
set title "Thickness waves: RMS error after half a period against mesh resolution"
set xlabel "cells per side (square) / icosahedron edge subdivisions (sphere)"
set ylabel "RMS error [nm] (amplitude 20-60 nm)"
plot "doc/data/waves_square_space.csv" every ::1 using 1:2 with linespoints lw 2 title "square, no-flux wires", \
     "doc/data/waves_square_fixed_space.csv" every ::1 using 1:2 with linespoints lw 2 title "square, fixed-thickness wires", \
     "doc/data/waves_sphere_space.csv" every ::1 using 1:2 with linespoints lw 2 title "sphere, l=2 + l=3", \
     60*x**-2 with lines dt 2 lc "gray" title "order 2"

set output "doc/convergence_time.png"
set title "Thickness waves: temporal convergence (square 16x16, t = 0.64 s, lumped mass)"
set xlabel "time steps"
set ylabel "RMS difference to a fine-step reference [nm]"
plot "doc/data/waves_time_symplectic_euler.csv" every ::1 using 1:2 with linespoints lw 2 title "symplectic Euler (paper, explicit)", \
     "doc/data/waves_time_crank_nicolson.csv" every ::1 using 1:2 with linespoints lw 2 title "Crank-Nicolson (implicit)", \
     7*x**-1 with lines dt 2 lc "gray" title "order 1", \
     2.3*x**-2 with lines dt 3 lc "gray" title "order 2"

set output "doc/stability.png"
set title "Largest stable time step of the explicit wave step (square film, c = 3.16 cm/s)"
set xlabel "mesh size h [m]"
set ylabel "dt_{max} [s]"
set key top left
plot "doc/data/waves_stability.csv" every ::1 using (0.1/$1):2 with points pt 7 ps 1.5 title "measured (bisection on runs)", \
     "doc/data/waves_stability.csv" every ::1 using (0.1/$1):4 with lines lw 2 title "2 / (c sqrt(lambda_{max}(M^{-1}K)))"
set key top right

set output "doc/curvature.png"
set title "Weak Laplace-Beltrami of the coordinates against the mean-curvature normal (icosphere)"
set xlabel "icosahedron edge subdivisions"
set ylabel "relative error"
plot "doc/data/curvature_sphere_consistent.csv" every ::1 using 1:2 with linespoints lw 2 title "L2, consistent mass", \
     "doc/data/curvature_sphere_lumped.csv" every ::1 using 1:2 with linespoints lw 2 title "L2, lumped mass", \
     "doc/data/curvature_sphere_weak.csv" every ::1 using 1:2 with linespoints lw 2 title "weak residual, H^{-1}", \
     0.2*x**-1 with lines dt 2 lc "gray" title "order 1", \
     0.01*x**-2 with lines dt 3 lc "gray" title "order 2"

set output "doc/scaling.png"
set title "Cost against mesh size (icospheres, 2 cores, Release)"
set xlabel "vertices"
set ylabel "wall time [ms]"
set key top left
plot "doc/data/wave_benchmark.csv" every ::1 using 1:5 with linespoints lw 2 title "assembly of M, K, G", \
     "doc/data/wave_benchmark.csv" every ::1 using 1:6 with linespoints lw 2 title "explicit wave step", \
     "doc/data/wave_benchmark.csv" every ::1 using 1:8 with linespoints lw 2 title "Crank-Nicolson step, UMFPACK", \
     "doc/data/wave_benchmark.csv" every ::1 using 1:10 with linespoints lw 2 title "Crank-Nicolson step, CG + AMG", \
     "doc/data/wave_benchmark.csv" every ::1 using 1:7 with linespoints lw 1 dt 2 title "UMFPACK factorisation (once)", \
     1e-5*x with lines dt 3 lc "gray" title "linear"

# --- film flow ---------------------------------------------------------------
set key top right
set output "doc/draining_equilibrium.png"
set title "Draining to the exponential equilibrium (10 cm vertical film, l = 3 cm)"
set xlabel "cells per side"
set ylabel "RMS error against h_0 exp(-z/l) [nm]"
plot "doc/data/draining_equilibrium_coupled.csv" every ::1 using 1:2 with linespoints lw 2 title "coupled, weak wire condition", \
     "doc/data/draining_equilibrium_coupled_strong_wires.csv" every ::1 using 1:2 with linespoints lw 2 title "coupled, strong wire condition (paper)", \
     "doc/data/draining_equilibrium_split.csv" every ::1 using 1:2 with linespoints lw 2 title "split (paper): does not drain", \
     600*x**-2 with lines dt 2 lc "gray" title "order 2"

set output "doc/draining_transient.png"
set title "Exact draining transient (first mode, 5 nm): coupled scheme"
set xlabel "cells per side / steps"
set ylabel "RMS error [nm]"
plot "doc/data/draining_transient_space.csv" every ::1 using 1:2 with linespoints lw 2 title "space (dt = 1e-5 s), vs exact", \
     "doc/data/draining_transient_time.csv" every ::1 using 1:2 with linespoints lw 2 title "time (16x16), backward Euler, vs a 51200-step run", \
     "doc/data/time_integration_transient.csv" every ::1 using 1:2 with linespoints lw 2 title "time (16x16), trapezoidal, vs a 25600-step run", \
     1000*x**-2 with lines dt 2 lc "gray" title "order 2", \
     15*x**-1 with lines dt 3 lc "gray" title "order 1"

set output "doc/flow_stability.png"
set title "Largest stable time step of each flow scheme (draining, stirred start)"
set xlabel "mesh size h [m]"
set ylabel "dt_{max} [s]"
set key bottom right
plot "doc/data/flow_stability.csv" every ::1 using (0.1/$1):2 with linespoints lw 2 pt 7 title "split (explicit waves): dt prop. to h/c", \
     "doc/data/flow_stability.csv" every ::1 using (0.1/$1):4 with linespoints lw 2 pt 5 title "coupled, backward Euler: set by the flow (positivity), not by h", \
     "doc/data/flow_stability.csv" every ::1 using (0.1/$1):6 with linespoints lw 2 pt 9 title "coupled, trapezoidal: prop. to h/c (short waves undamped)", \
     "doc/data/flow_stability.csv" every ::1 using (0.1/$1):5 with linespoints lw 2 pt 13 title "coupled, TR-BDF2", \
     "doc/data/flow_stability.csv" every ::1 using (0.1/$1):7 with linespoints lw 2 pt 11 title "coupled, upwind flux: stable at the 10 s cap"


set output "doc/time_integration.png"
set title "Temporal convergence of the coupled step (16x16, vs a 25600-step trapezoidal run)"
set xlabel "steps"
set ylabel "RMS difference [nm]"
set key bottom left
set format y "10^{%L}"
plot "doc/data/time_integration_transient.csv" every ::1 using 1:2 with linespoints lw 2 pt 7 title "trapezoidal, exact transient", \
     "doc/data/time_integration_transient.csv" every ::1 using 1:4 with linespoints lw 2 pt 5 title "backward Euler, exact transient", \
     "doc/data/time_integration_transient.csv" every ::1 using 1:5 with linespoints lw 2 pt 13 title "TR-BDF2, exact transient", \
     "doc/data/time_integration_nonlinear.csv" every ::1 using 1:2 with linespoints lw 2 pt 9 title "trapezoidal, draining from uniform", \
     "doc/data/time_integration_nonlinear.csv" every ::1 using 1:5 with linespoints lw 2 pt 15 title "TR-BDF2, draining from uniform", \
     "doc/data/time_integration_nonlinear.csv" every ::1 using 1:4 with linespoints lw 2 pt 11 title "backward Euler, draining from uniform", \
     20*x**-2 with lines dt 2 lc "gray" title "order 2", \
     2*x**-1 with lines dt 3 lc "gray" title "order 1"
set format y "%g"

set output "doc/tradeoff_time.png"
set title "Error against cost in time: exact draining transient to t = 0.5 s (direct solver, no advection)"
set xlabel "wall time [s]"
set ylabel "RMS error vs exact [nm]"
set key outside right
plot for [N in "16 32 64"] "< awk -F, '$1==\"backward_euler\" && $2==".N."' doc/data/flow_time_tradeoffs.csv" using 6:5 with linespoints pt 7 title "backward Euler, ".N."^2", \
     for [N in "16 32 64"] "< awk -F, '$1==\"trapezoidal\" && $2==".N."' doc/data/flow_time_tradeoffs.csv" using 6:5 with linespoints pt 5 title "trapezoidal, ".N."^2", \
     for [N in "16 32 64"] "< awk -F, '$1==\"tr_bdf2\" && $2==".N."' doc/data/flow_time_tradeoffs.csv" using 6:5 with linespoints pt 13 title "TR-BDF2, ".N."^2", \
     for [N in "16 32 64"] "< awk -F, '$1==\"upwind\" && $2==".N."' doc/data/flow_time_tradeoffs.csv" using 6:5 with linespoints pt 9 dt 2 title "upwind flux, ".N."^2"
set key top right

set output "doc/spurious_velocity.png"
set title "Velocity left at the draining equilibrium (10 cm vertical film, gamma = 40/s, t = 4 s)"
set xlabel "cells per side"
set ylabel "max |u| [m/s]"
set key center right
set xrange [6:80]
plot "doc/data/spurious_velocity.csv" every ::1 using 1:2 with linespoints lw 2 pt 7 title "centred pressure force", \
     "doc/data/spurious_velocity.csv" every ::1 using 1:8 with linespoints lw 2 pt 5 title "well-balanced (round-off)", \
     0.05*x**-1 with lines dt 2 lc "gray" title "order 1"
set autoscale x
set key top right

set output "doc/tradeoff_draining.png"
set title "Speed against accuracy: draining transient (every scheme, advection, solver, 8^2..64^2)"
set xlabel "wall time [s]"
set ylabel "RMS error at t = 0.1 s [nm]"
set key outside right
plot "< awk -F, '$1==\"draining\" && $2==\"coupled\" && $4==\"direct\"' doc/data/flow_tradeoffs.csv" using 8:7 with points pt 7 ps 1.3 title "coupled, direct", \
     "< awk -F, '$1==\"draining\" && $2==\"coupled\" && $4==\"amg\"' doc/data/flow_tradeoffs.csv" using 8:7 with points pt 5 ps 1.3 title "coupled, AMG", \
     "< awk -F, '$1==\"draining\" && $2==\"coupled\" && $4==\"cg\"' doc/data/flow_tradeoffs.csv" using 8:7 with points pt 9 ps 1.3 title "coupled, Jacobi-CG", \
     "< awk -F, '$1==\"draining\" && $2==\"coupled_trapezoidal\"' doc/data/flow_tradeoffs.csv" using 8:7 with points pt 11 ps 1.3 title "coupled trapezoidal, any solver", \
     "< awk -F, '$1==\"draining\" && $2==\"coupled_tr_bdf2\"' doc/data/flow_tradeoffs.csv" using 8:7 with points pt 15 ps 1.3 title "coupled TR-BDF2, any solver", \
     "< awk -F, '$1==\"draining\" && $2==\"coupled_upwind\"' doc/data/flow_tradeoffs.csv" using 8:7 with points pt 13 ps 1.3 title "coupled upwind flux, direct", \
     "< awk -F, '$1==\"draining\" && $7!=\"nan\"' doc/data/flow_tradeoffs.csv | sort -t, -k8,8g | awk -F, 'NR==1||$7<best{best=$7; print}'" using 8:7 with steps lw 2 lc "black" title "Pareto front"
set label 1 "split scheme: breaks down (negative thickness at the thin top, t = 0.09 s) on every mesh" at graph 0.02, graph 0.04 font ",9"

unset label 1
set output "doc/tradeoff_rotation.png"
set title "Speed against accuracy: solid-body rotation of a blob (one turn, Courant number about 1)"
set xlabel "wall time [s]"
set ylabel "RMS error after one turn [nm]"
plot "< awk -F, '$1==\"rotation\" && $3==\"semi-lagrangian\"' doc/data/flow_tradeoffs.csv" using 8:7 with linespoints pt 7 ps 1.3 title "semi-Lagrangian", \
     "< awk -F, '$1==\"rotation\" && $3==\"bfecc\"' doc/data/flow_tradeoffs.csv" using 8:7 with linespoints pt 5 ps 1.3 title "BFECC", \
     "< awk -F, '$1==\"rotation\"' doc/data/flow_tradeoffs.csv | sort -t, -k8,8g | awk -F, 'NR==1||$7<best{best=$7; print}'" using 8:7 with steps lw 2 lc "black" title "Pareto front"
set key top right

set output "doc/flow_scaling.png"
set title "Film flow step (coupled + semi-Lagrangian) against mesh size (icospheres, 2 cores)"
set xlabel "vertices"
set ylabel "ms per step"
set key top left
set logscale xy
plot "< awk -F, '$2==\"direct\"' doc/data/flow_icospheres.csv" using 1:3 with linespoints lw 2 title "UMFPACK (factored once)", \
     "< awk -F, '$2==\"amg\"' doc/data/flow_icospheres.csv" using 1:3 with linespoints lw 2 title "CG + AMG", \
     "< awk -F, '$2==\"cg\"' doc/data/flow_icospheres.csv" using 1:3 with linespoints lw 2 title "CG + Jacobi", \
     "< awk -F, '$2==\"cg\"' doc/data/flow_icospheres.csv" using 1:4 with linespoints lw 1 dt 2 title "of which: advection of u", \
     6.47 with lines dt 3 lc "black" title "giantBubble.obj (20,939 vertices): 6.5 ms (authors' code: 155.8 ms)"

set output "doc/foam_convergence.png"
set title "Three films at one Plateau border: RMS error against resolution"
set xlabel "cells per side of each film"
set ylabel "RMS error [nm]"
set xrange [6:80]
set key inside bottom left
plot "doc/data/foam_three_films_equilibrium.csv" every ::1 using 1:2 with linespoints lw 2 title "draining equilibrium h0 exp(-z/l), coupled (films of different sizes)", \
     "doc/data/foam_waves_symm.csv" every ::1 using 1:2 with linespoints lw 2 title "thickness wave, symmetric mode", \
     "doc/data/foam_waves_mode.csv" every ::1 using 1:2 with linespoints lw 2 title "thickness wave, mode (1, -1, 0)", \
     600*x**-2 with lines dt 2 lc "gray" title "order 2"

set output "doc/foam_border_jump.png"
set title "Ten-bubble cluster at equilibrium: net conormal flux through the Plateau borders"
set xlabel "refinement factor (1:4 splits of the 8 mm gmsh mesh)"
set ylabel "relative to the gravity flux (RMS over border edges)"
set xrange [0.8:5]
plot "doc/data/foam_border_flux_jump.csv" every ::1 using 1:2 with linespoints lw 2 title "measured", \
     0.008*x**-1 with lines dt 2 lc "gray" title "order 1"
set autoscale x
set key top right

set termoption noenhanced
set output "doc/motion_convergence.png"
set title "Moving films: error against mesh resolution"
set xlabel "resolution (relative: catenoid 1/size factor, sphere 2^level / 8, square cells / 16)"
set ylabel "relative error"
set logscale xy
set xrange [0.8:5]
set key top right
plot "doc/data/motion_catenoid.csv" using 1:2 with linespoints lw 2 title "catenoid neck radius vs a (R = a cosh(d/2a))", \
     "doc/data/motion_oscillation_l2_mesh.csv" using ($1/8):2 with linespoints lw 2 title "l = 2 oscillation frequency vs linear theory", \
     "doc/data/motion_oscillation_l3_mesh.csv" using ($1/8):2 with linespoints lw 2 title "l = 3 oscillation frequency vs linear theory", \
     "doc/data/motion_relaxation_remap.csv" using ($1/16):2 with linespoints lw 2 title "bump re-sampled by 20 relaxation slides (cells / 16)", \
     4e-4*x**-2 with lines dt 2 lc "gray" title "order 2"
set autoscale x

set output "doc/motion_stability_limit.png"
set title "Explicit normal step (symplectic Euler): stability limit, bisection vs estimate"
set xlabel "nominal edge 2^-level x sqrt(h / 500 nm), relative to level 2 at 500 nm"
set ylabel "largest stable dt [s]"
set key top left
plot "doc/data/motion_stability_limit.csv" using (2**(2-$1)*sqrt($3/500)):4 with points pt 6 ps 2 lw 2 title "estimate 2/sqrt(lambda_max(2 sigma D^-1 K))", \
     "doc/data/motion_stability_limit.csv" using (2**(2-$1)*sqrt($3/500)):5 with points pt 2 ps 2 lw 2 title "measured (bisection, 300 steps, +-0.3 %)", \
     0.000425943*x with lines dt 2 lc "gray" title "proportional"
unset logscale
set termoption enhanced

# The 10^5-step long run (benchmarks/long_run.cc, tools/run long-run).
set output "doc/long_run.png"
set terminal pngcairo size 900,900 font "DejaVu Sans,11"
set multiplot layout 3,1 title "Sphere swirl, 40,962 vertices, 10^5 steps of 10 ms (tools/run long-run)"
unset title
unset logscale
set grid
set xlabel "step"
set xrange [0:100000]
set key top left
set logscale y
set ylabel "|relative mass drift|"
plot "doc/data/long_run.csv" every ::2 using 1:(abs($3)) with linespoints pt 7 ps 0.5 lw 1 title "film mass", \
     1e-12 with lines dt 2 lc "gray" title "test bound 1e-12"
unset logscale y
set ylabel "memory [MB]"
set yrange [0:*]
plot "doc/data/long_run.csv" every ::1 using 1:9 with lines lw 2 title "resident", \
     "doc/data/long_run.csv" every ::1 using 1:10 with lines lw 2 dt 2 title "peak"
set ylabel "wall time per step [ms]"
plot "doc/data/long_run.csv" every ::2 using 1:11 with linespoints pt 7 ps 0.5 lw 1 title "mean over each 1,000 steps (2 threads; other work shared the cores at times)"
set autoscale xy
unset multiplot
set terminal pngcairo size 900,600 font "DejaVu Sans,11"

set output "doc/ten_bubbles_relax_angles.png"
set title "The gmsh ten-bubble cluster relaxing for 60 ms: angles between the films at the borders"
unset logscale
set xlabel "angle between two films at a border edge [degrees] (bins of 5; 120 at rest)"
set ylabel "film pairs"
set key top left
set style fill solid 0.5
set boxwidth 2
set xrange [0:180]
set yrange [0:*]
plot "doc/data/ten_bubbles_relax_angles.csv" every ::1 using ($1+1.5):2 with boxes title "start (gmsh's fused spheres)", \
     "doc/data/ten_bubbles_relax_angles.csv" every ::1 using ($1+3.5):3 with boxes title "after 60 steps"

set output "doc/ten_bubbles_relax_quality.png"
set title "gmsh ten-bubble cluster: triangle shape quality as generated and after relaxing 60 ms"
set xlabel "shape quality 4 sqrt(3) A / sum of squared edges (bins of 0.05)"
set ylabel "triangles"
set boxwidth 0.02
set xrange [0:1]
plot "doc/data/ten_bubbles_relax_quality.csv" every ::1 using ($1+0.015):2 with boxes title "as generated by gmsh", \
     "doc/data/ten_bubbles_relax_quality.csv" every ::1 using ($1+0.035):3 with boxes title "relaxed (remeshed every step)"
set autoscale xy

set output "doc/remesh_quality.png"
set title "10bubbles.obj: triangle shape quality before and after the input remesh (with T1 pops)"
unset logscale
set xlabel "shape quality 4 sqrt(3) A / sum of squared edges (bins of 0.05)"
set ylabel "triangles"
set key top left
set style fill solid 0.5
set boxwidth 0.02
set xrange [0:1]
set yrange [0:*]
plot "doc/data/remesh_quality_histogram.csv" every ::1 using ($1+0.015):2 with boxes title "input (authors' mesh)", \
     "doc/data/remesh_quality_histogram.csv" every ::1 using ($1+0.035):3 with boxes title "remeshed"
set autoscale xy
