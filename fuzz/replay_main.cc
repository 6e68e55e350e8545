// Runs a fuzz harness once on each file given (or on every file of each
// folder given), without libFuzzer: the seed corpus and the inputs that once
// crashed are regression tests in the normal build (tests/CMakeLists.txt).

#include <deal.II/base/mpi.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);

int main(int argc, char **argv)
{
  namespace fs            = std::filesystem;
  const std::string program = fs::path(argv[0]).filename().string();
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--help" || std::string(argv[k]) == "-h")
      {
        std::cout << "usage: " << program << " FILE|FOLDER ...\n"
                  << "Runs the fuzz harness once on each file given, or on every file of each "
                     "folder given; a path that does not exist is noted and skipped (a harness "
                     "may have no regressions yet). Exits 1 if no input was found.\n";
        return 0;
      }
  for (int k = 1; k < argc; ++k)
    if (argv[k][0] == '-')
      {
        std::cerr << program << ": error: unknown option '" << argv[k] << "' (see --help)\n";
        return 1;
      }
  if (argc < 2)
    {
      std::cerr << program << ": error: no FILE or FOLDER to replay (see --help)\n";
      return 1;
    }
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  std::vector<fs::path> inputs;
  for (int k = 1; k < argc; ++k)
    if (!fs::exists(argv[k]))
      std::cout << "(no " << argv[k] << ")" << std::endl;
    else if (fs::is_directory(argv[k]))
      {
        for (const auto &entry : fs::directory_iterator(argv[k]))
          if (entry.is_regular_file())
            inputs.push_back(entry.path());
      }
    else
      inputs.emplace_back(argv[k]);
  for (const auto &input : inputs)
    {
      std::ifstream     in(input, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      std::cout << "replay " << input.filename().string() << " (" << bytes.size() << " bytes)" << std::endl;
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t *>(bytes.data()), bytes.size());
    }
  std::cout << "OK: replayed " << inputs.size() << " input(s)" << std::endl;
  return inputs.empty() ? 1 : 0;
}
