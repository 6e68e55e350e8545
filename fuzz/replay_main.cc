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
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  namespace fs = std::filesystem;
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
