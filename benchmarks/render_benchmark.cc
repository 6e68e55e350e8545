// Cost of an image (doc/rendering.md, "Cost"): 640x480 of the gmsh cluster
// of 100 bubbles (prm/bubble_cluster.prm with the cluster of
// lamella-foam-benchmark: ~25k vertices, ~52k triangles) from the scene's
// camera, in each look, at 1, 4 (the default) and 16 rays a pixel, on one
// core and on two. The thickness is a draining profile (thin on top,
// thick below) so that the picture shows colours; the cost does not depend
// on it. Then every scene in prm/ as it sets up its images (camera, size,
// look, rays), on its initial film. Release build. Writes
// render_benchmark.csv and render_scenes.csv into --csv-dir only and, with
// --image FILE, the foam's default image (studio, 4 rays) as a PNG.
//
//   lamella-render-benchmark [--source-dir DIR] [--csv-dir DIR] [--images N] [--image FILE]
//                            [--case LOOK:RAYS:THREADS]

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <lamella/app/simulation.h>
#include <lamella/render/film_renderer.h>

#include "benchmark_options.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>

using namespace lamella;

int main(int argc, char **argv)
{
  std::string  src = ".", csv_dir, image_file, only_case;
  unsigned int repeats = 5;
  benchmarks::CommandLine cli("lamella-render-benchmark",
                              "Cost of a 640x480 image of the 100-bubble gmsh foam per look, rays a pixel "
                              "and threads (doc/rendering.md).");
  cli.source_dir(src);
  cli.csv_dir(csv_dir, "render_benchmark.csv");
  cli.count("--images", "images timed per case (after one untimed)", repeats, 1);
  cli.text("--image", "FILE", "write the default image (studio, 4 rays a pixel) to FILE", image_file);
  cli.text("--case", "LOOK:RAYS:THREADS", "time only this case of the foam (e.g. studio:4:2), not the scenes",
           only_case);
  cli.parse(argc, argv);
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  try
    {
      // The foam as lamella-foam-benchmark makes it; no step is taken.
      Simulation sim(src + "/prm/bubble_cluster.prm",
                     {"Mesh/Bubble cluster/Number of bubbles=100", "Mesh/Bubble cluster/Radius range=0.01, 0.0175",
                      "Mesh/Bubble cluster/Seed=1", "Mesh/Bubble cluster/Mesh size=0.0032", "Images/Interval=0",
                      "Output/Directory=", "Output/Progress=false"});
      const SurfaceMesh &mesh = sim.state().mesh;
      double             low = mesh.vertices[0][2], high = low;
      for (const auto &p : mesh.vertices)
        {
          low  = std::min(low, p[2]);
          high = std::max(high, p[2]);
        }
      std::vector<double> thickness(mesh.n_vertices());
      for (unsigned int v = 0; v < mesh.n_vertices(); ++v)
        thickness[v] = 1e-9 * (150 + 850 * std::pow((high - mesh.vertices[v][2]) / (high - low), 1.5));

      // The camera of prm/bubble_cluster.prm.
      render::Camera camera;
      camera.position              = dealii::Point<3>(0.16, -0.24, 0.1);
      camera.target                = dealii::Point<3>(0, 0, 0);
      camera.field_of_view_degrees = 38;
      render::film_reflectance(1e-7, 1.0); // the table, built once, not timed

      std::ofstream csv = benchmarks::csv_file(csv_dir, "render_benchmark.csv");
      csv << "look,samples_per_pixel,threads,ms_per_image,vertices,triangles\n";
      std::cout << "640x480 images of the 100-bubble foam (" << mesh.n_vertices() << " vertices, "
                << mesh.n_triangles() << " triangles), ms per image, mean of " << repeats << ":\n";
      for (const std::string look : {"studio", "sky"})
        for (const unsigned int rays : {1u, 4u, 16u})
          for (const unsigned int threads : {1u, 2u})
            {
              if (!only_case.empty() && only_case != look + ":" + std::to_string(rays) + ":" + std::to_string(threads))
                continue;
              dealii::MultithreadInfo::set_thread_limit(threads);
              render::FilmRenderer renderer;
              renderer.set_camera(camera);
              renderer.set_samples_per_pixel(rays);
              if (look == "sky")
                renderer.set_environment(render::Environment::sky(0.18));
              const render::RgbImage first = renderer.image(mesh, thickness); // builds the scene
              if (!image_file.empty() && look == "studio" && rays == 4 && threads == 2)
                render::write_png(image_file, first);
              const auto start = std::chrono::steady_clock::now();
              for (unsigned int k = 0; k < repeats; ++k)
                renderer.image(mesh, thickness);
              const double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
                repeats;
              std::cout << "  " << std::setw(6) << look << ", " << std::setw(2) << rays << " rays a pixel, "
                        << threads << " thread(s): " << std::fixed << std::setprecision(1) << ms << " ms\n";
              csv << look << "," << rays << "," << threads << "," << ms << "," << mesh.n_vertices() << ","
                  << mesh.n_triangles() << "\n";
            }
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella-render-benchmark: " << e.what() << "\n";
      return 1;
    }
  if (!only_case.empty())
    return 0;
  try
    {
      // The scenes as they are, on both cores: the images of their start.
      dealii::MultithreadInfo::set_thread_limit(2);
      std::vector<std::string> scenes;
      for (const auto &entry : std::filesystem::directory_iterator(src + "/prm"))
        if (entry.path().extension() == ".prm")
          scenes.push_back(entry.path().string());
      std::sort(scenes.begin(), scenes.end());
      std::ofstream csv = benchmarks::csv_file(csv_dir, "render_scenes.csv");
      csv << "scene,triangles,width,height,samples_per_pixel,look,ms_per_image\n";
      std::cout << "each scene's images, its first state, 2 threads, ms per image, mean of " << repeats << ":\n";
      for (const std::string &scene : scenes)
        {
          Simulation sim(scene, {"Output/Directory=", "Output/Progress=false"});
          render::FilmRenderer      &renderer = sim.film_renderer();
          const SurfaceMesh         &mesh     = sim.state().mesh;
          const std::vector<double>  h(sim.state().thickness.begin(), sim.state().thickness.end());
          renderer.image(mesh, h);
          const auto start = std::chrono::steady_clock::now();
          for (unsigned int k = 0; k < repeats; ++k)
            renderer.image(mesh, h);
          const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / repeats;
          const std::string name = std::filesystem::path(scene).stem().string();
          const auto       &c    = renderer.camera();
          std::cout << "  " << std::setw(24) << std::left << name << std::right << std::setw(7)
                    << mesh.n_triangles() << " triangles, " << c.width << "x" << c.height << ", "
                    << renderer.samples_per_pixel() << " rays, " << renderer.environment().name() << ": "
                    << std::fixed << std::setprecision(1) << ms << " ms\n";
          csv << name << "," << mesh.n_triangles() << "," << c.width << "," << c.height << ","
              << renderer.samples_per_pixel() << "," << renderer.environment().name() << "," << ms << "\n";
        }
    }
  catch (const std::exception &e)
    {
      std::cerr << "lamella-render-benchmark: " << e.what() << "\n";
      return 1;
    }
  return 0;
}
