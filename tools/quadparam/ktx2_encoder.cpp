// KTX2 through the `basisu` program: posix_spawn (argument vector, no shell), its output into a log
// file that a failure quotes.
#include "ktx2_encoder.h"

#include "quadparam/mesh/image_io.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>

extern char** environ;

namespace fs = std::filesystem;
using namespace quadparam;

namespace qp_tool {

namespace {

bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::vector<std::uint8_t> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

//! Runs argv[0] with argv, stdout and stderr into `log`; the exit status (-1: not started).
int run(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

} // namespace

std::optional<fs::path> find_basisu() {
  if (const char* env = std::getenv("QUADPARAM_BASISU"); env != nullptr && *env != '\0')
    return executable(env) ? std::optional<fs::path>(fs::path(env)) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && executable(fs::path(dir) / "basisu")) return fs::path(dir) / "basisu";
  return std::nullopt;
}

std::vector<std::uint8_t> encode_ktx2(const Image& image, Ktx2Content content, int quality, const fs::path& basisu,
                                      const fs::path& work_dir) {
  static std::mutex one_at_a_time;
  static std::atomic<int> counter{0};
  const std::lock_guard<std::mutex> lock(one_at_a_time);
  fs::create_directories(work_dir);
  const std::string stem = "ktx2_" + std::to_string(counter++);
  const fs::path png = work_dir / (stem + ".png"), ktx2 = work_dir / (stem + ".ktx2"), log = work_dir / (stem + ".log");
  write_image(png.string(), image);
  std::vector<std::string> args{basisu.string(), "-ktx2", "-mipmap", "-mip_clamp"};
  if (content == Ktx2Content::color) {
    args.insert(args.end(), {"-q", std::to_string(std::clamp(quality, 1, 255))});
  } else {
    // UASTC level 1 with rate-distortion optimization (single-threaded RDO, so the bytes do not
    // depend on the machine's cores), then zstd: spot's 1024^2 map 1.06 MB at level 0 without RDO,
    // 0.71 MB so (6 s of one core), 0.79 MB at level 2 (13 s)
    args.insert(args.end(), {"-uastc", "-uastc_level", "1", "-uastc_rdo_l", "1.0", "-uastc_rdo_m", "-normal_map",
                             "-mip_renorm"});
  }
  args.insert(args.end(), {"-file", png.string(), "-output_file", ktx2.string()});
  const int status = run(args, log);
  std::vector<std::uint8_t> bytes = status == 0 ? read_all(ktx2) : std::vector<std::uint8_t>{};
  std::string message;
  if (bytes.empty()) {
    const std::vector<std::uint8_t> text = read_all(log);
    message = std::string(text.begin(), text.end());
    if (message.size() > 600) message = message.substr(message.size() - 600);
  }
  std::error_code ec;
  fs::remove(png, ec);
  fs::remove(ktx2, ec);
  fs::remove(log, ec);
  if (status == -1) throw ProcessingError("KTX2: cannot run " + basisu.string());
  if (bytes.empty())
    throw ProcessingError("KTX2: " + basisu.string() + " failed (exit " + std::to_string(status) + "): " + message);
  return bytes;
}

} // namespace qp_tool
