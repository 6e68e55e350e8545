#include <lamella/io/digest.h>
#include <lamella/io/run_identity.h>

#include <chrono>
#include <filesystem>
#include <random>

#include <unistd.h>

namespace lamella
{
  RunIdentity new_run_identity(const std::string &scene_file, const std::string &scene_text,
                               const std::vector<std::string> &overrides)
  {
    // Two runs started at once from the same scene (a study, a script) must
    // still differ: the system's entropy, else the clock and the process.
    std::uint64_t id = std::chrono::system_clock::now().time_since_epoch().count() ^
                       (std::uint64_t(::getpid()) << 40);
    try
      {
        std::random_device entropy;
        id ^= (std::uint64_t(entropy()) << 32) ^ entropy();
      }
    catch (const std::exception &)
      {}
    RunIdentity identity;
    identity.run_id = hex_digits(id);

    std::uint64_t scene = fnv1a(scene_text.data(), scene_text.size());
    for (const auto &o : overrides)
      {
        scene = fnv1a("\n", 1, scene);
        scene = fnv1a(o.data(), o.size(), scene);
      }
    identity.scene_digest = hex_digits(scene);
    std::error_code ec;
    const auto      absolute = std::filesystem::absolute(scene_file, ec);
    identity.scene_file      = ec ? scene_file : absolute.lexically_normal().string();
    return identity;
  }
} // namespace lamella
