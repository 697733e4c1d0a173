// Fuzz target: the proofs by which a command decides that it wrote an existing output and may
// replace it (io/output_path.h): a run folder's manifest.json (run_folder FolderOwnership), a
// reproduce folder's reproduce.json (ReproduceFolderOwnership), an MP4's metadata (render
// VideoOwnership), a frame folder's PNGs (FramesOwnership), and the temporary names of
// io/temporary.h.
// Input: the manifest text, then "%%reproduce.json%%\n" and its text, then "%%mp4%%\n" and the video
// bytes, then "%%names%%\n" and entry names one per line (each becomes an empty file of the folder
// when it is a plain name). Checked beyond "no crash, leak, UB or hang": nothing throws; a folder
// with an entry that no record lists (and that is no refshape temporary) is never proven
// refshape's; every plain name's temporary name fits NAME_MAX and parses back to this process.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>

#include "fuzz_util.h"
#include "refshape/io/temporary.h"
#include "refshape/render/run_renderer.h"
#include "refshape/render/video_writer.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/experiments/reproduce/reproduce.h"

namespace {

std::string_view Cut(std::string_view* rest, std::string_view separator) {
  const std::size_t at = rest->find(separator);
  if (at == std::string_view::npos) {
    const std::string_view all = *rest;
    *rest = {};
    return all;
  }
  const std::string_view head = rest->substr(0, at);
  *rest = rest->substr(at + separator.size());
  return head;
}

bool PlainName(const std::string& n) {
  return !n.empty() && n.size() <= 255 && n != "." && n != ".." && n.find('/') == std::string::npos &&
         n.find('\0') == std::string::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace refshape;
  namespace fs = std::filesystem;
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  const std::string_view manifest = Cut(&rest, "%%reproduce.json%%\n");
  const std::string_view record = Cut(&rest, "%%mp4%%\n");
  const std::string_view mp4 = Cut(&rest, "%%names%%\n");
  const std::string_view names = rest;

  const fs::path dir = fuzz::ScratchDir() / "out";
  std::error_code ec;
  fs::remove_all(dir, ec);
  auto put = [&](const std::string& name, std::string_view bytes) {
    fuzz::WriteInput(fs::path("out") / name, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  };
  put("manifest.json", manifest);
  put("reproduce.json", record);
  put("video.mp4", mp4);
  // An entry whose name occurs nowhere in a record (and is no temporary) cannot be listed by it;
  // the records are read as written, without escapes (a backslash could spell a name otherwise).
  bool unlisted_by_manifest = false, unlisted_by_record = false;
  std::istringstream lines{std::string(names)};
  for (std::string n; std::getline(lines, n);) {
    if (!PlainName(n)) continue;
    const std::string tmp = io::TemporaryName(n, "tmp");
    const std::optional<io::ParsedTemporary> t = io::ParseTemporaryName(tmp);
    if (tmp.size() > 255 || !t || t->kind != "tmp" || t->owner.pid != static_cast<long>(::getpid())) {
      std::fprintf(stderr, "output proof: the temporary name of '%s' is '%s'\n", n.c_str(), tmp.c_str());
      std::abort();
    }
    if (n == "manifest.json" || n == "reproduce.json" || n == "video.mp4") continue;
    put(n, "");
    // Only simple names: YAML could fold or spell others differently from the input's bytes; and
    // not the run's own file names (a manifest from before the checksums lists them implicitly).
    if (io::ParseTemporaryName(n).has_value() ||
        n.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") != std::string::npos ||
        std::find(run_folder::RunFolderFiles().begin(), run_folder::RunFolderFiles().end(), n) !=
            run_folder::RunFolderFiles().end())
      continue;
    unlisted_by_manifest = unlisted_by_manifest || manifest.find(n) == std::string_view::npos;
    unlisted_by_record = unlisted_by_record || record.find(n) == std::string_view::npos;
  }
  const bool escapes = manifest.find('\\') != std::string_view::npos || record.find('\\') != std::string_view::npos;
  try {
    const std::string run = run_folder::FolderOwnership(dir, "run");
    // The folder always holds manifest.json, which is no frame: never a frame folder.
    if (render::FramesOwnership(dir).empty()) {
      std::fprintf(stderr, "output proof: a folder with a manifest.json was proven a frame folder\n");
      std::abort();
    }
    const std::string reproduce = experiments::ReproduceFolderOwnership(dir);
    (void)render::VideoOwnership(dir / "video.mp4");
    if (!escapes && ((unlisted_by_manifest && run.empty()) ||
                     (unlisted_by_record && reproduce.empty()))) {
      std::fprintf(stderr, "output proof: a folder with an entry no record lists was proven refshape's\n");
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "output proof: a proof threw: %s\n", e.what());
    std::abort();
  }
  return 0;
}
