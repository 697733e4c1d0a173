#include "fuzz_util.h"

#include <unistd.h>

#include <fstream>
#include <system_error>

namespace refshape::fuzz {
namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path dir;
  Scratch() {
    std::error_code ec;
    const fs::path shm("/dev/shm");
    const fs::path root = fs::is_directory(shm, ec) ? shm : fs::temp_directory_path();
    dir = root / ("refshape-fuzz-" + std::to_string(static_cast<long>(::getpid())));
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

const fs::path& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir;
}

fs::path WriteInput(const fs::path& relative, const std::uint8_t* data, std::size_t size) {
  const fs::path path = ScratchDir() / relative;
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

fs::path SourceDir() { return fs::path(REFSHAPE_SOURCE_DIR); }

void PrepareScratchTree() {
  static bool done = false;
  if (done) return;
  done = true;
  const fs::path src = SourceDir(), dst = ScratchDir();
  fs::create_directories(dst / "robots" / "lwr4plus_shadow_lite");
  fs::create_directory_symlink(src / "robots" / "lwr4plus", dst / "robots" / "lwr4plus");
  fs::create_directory_symlink(src / "robots" / "shadow_hand_lite", dst / "robots" / "shadow_hand_lite");
  for (const char* f : {"lwr4plus_shadow_lite.urdf", "profile.yaml"})
    fs::create_symlink(src / "robots" / "lwr4plus_shadow_lite" / f,
                       dst / "robots" / "lwr4plus_shadow_lite" / f);
  fs::create_directory_symlink(src / "robots" / "lwr4plus" / "meshes",
                               dst / "robots" / "lwr4plus_shadow_lite" / "meshes");
  fs::create_directories(dst / "scenarios" / "paper");
  for (const char* f : {"wood_contact.yaml", "human_contact.yaml", "paper/comparison_base.yaml"})
    fs::copy_file(src / "scenarios" / f, dst / "scenarios" / f, fs::copy_options::overwrite_existing);
}

}  // namespace refshape::fuzz
