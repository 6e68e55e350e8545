#include <lamella/io/external_program.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

namespace lamella
{
  std::string find_program(const std::string &program)
  {
    const char *path = std::getenv("PATH");
    std::istringstream folders(path ? path : "");
    std::string        folder;
    while (std::getline(folders, folder, ':'))
      {
        const std::string candidate = (folder.empty() ? "." : folder) + "/" + program;
        struct stat       info;
        if (::stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) &&
            ::access(candidate.c_str(), X_OK) == 0)
          return candidate;
      }
    return "";
  }

  ProgramResult run_program(const std::vector<std::string> &arguments, const std::string &log_file)
  {
    std::vector<char *> argv;
    for (const auto &a : arguments)
      argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);

    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&files, 1, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    pid_t     pid   = 0;
    const int error = posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    ProgramResult result;
    if (error != 0)
      {
        result.problem = arguments[0] + " could not be started: " + std::strerror(error);
        return result;
      }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR)
      {
      }
    std::string first_line;
    {
      std::ifstream log(log_file);
      std::getline(log, first_line);
    }
    std::remove(log_file.c_str());
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
      result.ok = true;
    else
      result.problem = arguments[0] +
                       (WIFEXITED(status) ? " failed (exit " + std::to_string(WEXITSTATUS(status)) + ")"
                                          : " was killed (signal " + std::to_string(WTERMSIG(status)) + ")") +
                       (first_line.empty() ? "" : ": " + first_line);
    return result;
  }
} // namespace lamella
