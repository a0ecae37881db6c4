// travex: the command users run. It only chooses which of its two sibling executables runs the
// subcommand and replaces itself with it (execv: same arguments, exit code and streams):
//   travex-lite  the subcommands that need neither PCL nor GDAL (`gtsp`, `params`), linked
//                against core and planning only, so it starts in milliseconds;
//   travex-all   every subcommand (`map`, `explore`, `bench`, … and the light ones too).
// Why: PCL's and GDAL's libraries are built with BIND_NOW and pull in ≈216 shared libraries whose
// loading and relocation took 0.29 s before `main` on an idle core, more than the 0.3 s budget of
// a whole `travex gtsp` run (docs/bench/gtsp.md). The launcher itself links only the C library.

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

/// The folder of this executable (from /proc/self/exe), with a trailing slash.
std::string selfDirectory() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  std::string path(buf);
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

bool isLight(const char* subcommand) {
  return std::strcmp(subcommand, "gtsp") == 0 || std::strcmp(subcommand, "params") == 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = selfDirectory();
  if (dir.empty()) {
    std::fprintf(stderr, "travex: cannot locate the travex executable (/proc/self/exe)\n");
    return 1;
  }
  const bool light = argc > 1 && isLight(argv[1]);
  const std::string target = dir + (light ? "travex-lite" : "travex-all");
  ::execv(target.c_str(), argv);
  std::fprintf(stderr, "travex: cannot run %s: %s (build or install it beside travex)\n",
               target.c_str(), std::strerror(errno));
  return 1;
}
