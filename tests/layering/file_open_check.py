#!/usr/bin/env python3
"""Every user file through io/: no raw file open outside io/ unless the allow-list names it.

Usage: file_open_check.py SOURCE_DIR     check the tree (exit 0 clean, 1 a violation)
       file_open_check.py --self-test    the check on trees it writes itself

io/README.md: everything that reads or writes a user's file goes through io (io/file_read.h's readers,
limits.h's ReadInputFile, the YAML loader, atomic_file.h's AtomicFile / WriteFileAtomically), so that
every command reports bad input the same way, refuses a FIFO or a device where a file belongs, and
never leaves a half-written file. This reads every .h/.cc/.cpp file of the source tree outside io/,
tests/, bench/ and build folders, drops comments and string literals' contents, and reports each
raw open it finds:
  - a stream constructed on a path: `std::ifstream in(path)`, `std::ofstream(path)`, `std::fstream f{p}`;
  - `.open(` on a stream, `fopen(`, `freopen(`, POSIX `open(` / `::open(` / `openat(` / `creat(`;
  - `posix_spawn_file_actions_addopen(` (a file opened for a child process).
A stream initialized from io (`std::ifstream in = io::OpenFileForReading(p)`) is not an open.
Directory listings (opendir, directory_iterator) and dlopen are not file opens.

A site that legitimately stays is listed in ALLOWED below: (file, text on the line, reason). Each
entry must still match a line (a stale entry is an error too), so the list stays true. Exit 0 when
every raw open is allowed, 1 otherwise, each violation printed as `file:line: ...`.
"""
import os
import re
import sys
import tempfile

# (file relative to the source tree, a piece of the line's code, why it stays outside io/)
ALLOWED = [
    ("cli/main.cc", 'std::ifstream in("/proc/self/maps")',
     "REFSHAPE_DUMP_MAPS, an undocumented test hook: the process's own /proc/self/maps, not a user file"),
    ("cli/main.cc", "std::ofstream out(file, std::ios::trunc)",
     "the same test hook's copy of the maps, at exit, to the file the test names"),
    ("render/src/image.cc", 'std::fopen(tmp.c_str(), "wb")',
     "libpng writes through a FILE*; the file is an io::ScopedTemporary renamed into place on success"),
    ("render/src/image.cc", 'std::fopen(path.c_str(), "rb")',
     "libpng reads through a FILE*; a failure is an io::InputError naming the file"),
    ("render/src/video_writer.cc", 'posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null"',
     "ffmpeg's stdout: /dev/null"),
    ("render/src/video_writer.cc", "posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_.path()",
     "ffmpeg's stderr into an io::ScopedTemporary log, read back through io for the error message"),
    ("run_folder/src/writer.cc", "fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)",
     "the run folder's digesting writer: it writes inside the folder's temporary (renamed into place "
     "as a whole), CRC-32s the bytes as they go and reports io::WriteFailed"),
    ("experiments/src/sweep/child_process.cc", "const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)",
     "a run's log: the descriptor becomes the child's stdout and stderr, a file that grows while the run goes"),
    ("experiments/src/sweep/child_process.cc", 'posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null"',
     "the child's stdin: /dev/null"),
    ("experiments/src/sweep/child_process.cc", 'const int null = ::open("/dev/null", O_RDONLY)',
     "the forked child's stdin: /dev/null"),
    ("experiments/src/sweep/folder_lock.cc", "fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT, 0644)",
     "the sweep folder's lock: flock(2) needs the descriptor, held open (and inherited) while the sweep runs"),
    ("experiments/src/analysis/plot_python.cc", 'posix_spawn_file_actions_addopen(&actions, 1, "/dev/null"',
     "the probe of the plotting Python: its stdout to /dev/null"),
    ("experiments/src/analysis/plot_python.cc", 'posix_spawn_file_actions_addopen(&actions, 2, "/dev/null"',
     "the probe of the plotting Python: its stderr to /dev/null"),
    ("experiments/src/sweep/sweep_engine.cc", "shard_out_.open(shard_file_, std::ios::binary | std::ios::app)",
     "a shard's attempt log, appended and flushed a line at a time (a crash leaves whole lines; a rename "
     "cannot serve an append)"),
    ("experiments/src/sweep/sweep_engine.cc", 'std::ofstream(file, std::ios::binary) << "point "',
     "a shard's claim marker: its name is the claim, which other processes read from runs/ at any time; "
     "written in place so that no second temporary name appears there (the note inside is for a human)"),
]

SKIP_DIRS = {"io", "tests", "bench", ".git", "node_modules"}
SOURCE_EXT = (".h", ".cc", ".cpp", ".hpp")

STREAM = r"std::(?:i|o)?fstream"
PATTERNS = [
    (re.compile(STREAM + r"\s+\w+\s*[({]"), "a file stream constructed on a path"),
    (re.compile(STREAM + r"\s*[({]"), "a file stream constructed on a path"),
    (re.compile(r"\.\s*open\s*\("), "a stream's open()"),
    (re.compile(r"(?<![\w.>])(?:std::)?f(?:re)?open\s*\("), "fopen"),
    (re.compile(r"(?<![\w.>])(?:::)?(?:open|openat|creat)\s*\("), "a POSIX open"),
    (re.compile(r"posix_spawn_file_actions_addopen\s*\("), "a file opened for a child process"),
]


def strip_code(text):
    """The text with comments removed and string/char literal contents kept (for the allow-list
    match) but marked, line structure kept. Returns the code lines."""
    out, i, n = [], 0, len(text)
    state = None
    while i < n:
        c = text[i]
        if state is None:
            if text.startswith("//", i):
                j = text.find("\n", i)
                i = n if j < 0 else j
                continue
            if text.startswith("/*", i):
                j = text.find("*/", i + 2)
                seg = text[i:(n if j < 0 else j + 2)]
                out.append("\n" * seg.count("\n"))
                i = n if j < 0 else j + 2
                continue
            if text.startswith('R"', i):
                m = re.match(r'R"([^(\s]*)\(', text[i:])
                if m:
                    end = text.find(")" + m.group(1) + '"', i)
                    end = n if end < 0 else end + len(m.group(1)) + 2
                    seg = text[i:end]
                    out.append('""' + "\n" * seg.count("\n"))
                    i = end
                    continue
            if c in "\"'":
                state = c
            out.append(c)
            i += 1
        else:
            if c == "\\" and i + 1 < n:
                out.append(text[i:i + 2])
                i += 2
                continue
            if c == state or c == "\n":
                state = None
            out.append(c)
            i += 1
    return "".join(out).split("\n")


def literal_free(line):
    """The line with the contents of string and char literals blanked (so that "open(" in a message
    is not an open)."""
    return re.sub(r'"(?:[^"\\]|\\.)*"', '""', re.sub(r"'(?:[^'\\]|\\.)*'", "''", line))


def source_files(root):
    for top in sorted(os.listdir(root)):
        full = os.path.join(root, top)
        if top in SKIP_DIRS or top.startswith(".") or top.startswith("build") or not os.path.isdir(full):
            continue
        for dirpath, dirnames, filenames in os.walk(full):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and not d.startswith("build"))
            for f in sorted(filenames):
                if f.endswith(SOURCE_EXT):
                    yield os.path.relpath(os.path.join(dirpath, f), root)


def check(root, allowed):
    problems, used = [], set()
    for rel in source_files(root):
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as f:
            lines = strip_code(f.read())
        for number, line in enumerate(lines, 1):
            code = literal_free(line)
            for pattern, what in PATTERNS:
                if not pattern.search(code):
                    continue
                hits = [k for k, (file, needle, _) in enumerate(allowed) if file == rel and needle in line]
                if hits:
                    used.update(hits)
                else:
                    problems.append(f"{rel}:{number}: {what} outside io/: `{line.strip()}`; allowed: io's "
                                    "readers and writers (io/file_read.h, io/atomic_file.h, io/limits.h), "
                                    "or an entry with its reason in tests/layering/file_open_check.py ALLOWED")
                break
    for k, (file, needle, reason) in enumerate(allowed):
        if k not in used:
            problems.append(f"{file}: the allow-list entry `{needle}` ({reason}) matches no open any more: "
                            "remove it from tests/layering/file_open_check.py ALLOWED")
    return problems


def self_test():
    def write(root, rel, text):
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)

    failures = []
    with tempfile.TemporaryDirectory() as root:
        write(root, "io/src/x.cc", 'std::ifstream in(path);\n')  # io itself may open
        write(root, "tests/t.cc", 'std::ofstream out(path);\n')  # tests may open
        write(root, "lib/src/ok.cc",
              '#include <fstream>\n'
              '// std::ifstream in(path);  a comment is no open\n'
              'std::ifstream in = io::OpenFileForReading(path);\n'
              'throw Error("cannot open(" + p + ")");\n'
              'void* h = dlopen(name, RTLD_NOW);\n'
              'if (DIR* d = ::opendir(dir)) {}\n'
              'const int fd = ::open("/dev/null", O_RDONLY);\n')
        allowed = [("lib/src/ok.cc", '::open("/dev/null"', "stdin of a child")]
        if check(root, allowed):
            failures.append("a clean tree was refused: %s" % check(root, allowed))
        cases = {
            "std::ifstream in(file, std::ios::binary);": "a file stream constructed on a path",
            "std::ofstream(file) << 1;": "a file stream constructed on a path",
            "std::fstream f{file};": "a file stream constructed on a path",
            "out.open(file);": "a stream's open()",
            'FILE* f = std::fopen(p, "rb");': "fopen",
            "int fd = open(p, O_RDONLY);": "a POSIX open",
            "int fd = ::openat(dir, p, O_RDONLY);": "a POSIX open",
            "posix_spawn_file_actions_addopen(&a, 1, log, O_WRONLY, 0);": "a file opened for a child process",
        }
        for code, what in cases.items():
            write(root, "lib/src/bad.cc", "#include <fstream>\n\n" + code + "\n")
            problems = check(root, allowed)
            if len(problems) != 1 or not problems[0].startswith("lib/src/bad.cc:3: " + what):
                failures.append(f"`{code}` gave {problems}")
        os.remove(os.path.join(root, "lib/src/bad.cc"))
        stale = allowed + [("lib/src/gone.cc", "std::ifstream in(x)", "was here")]
        problems = check(root, stale)
        if len(problems) != 1 or "matches no open any more" not in problems[0]:
            failures.append(f"a stale allow-list entry gave {problems}")
    for f in failures:
        print("self-test:", f)
    print("self-test:", "ok" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print(__doc__.strip().split("\n\n")[1], file=sys.stderr)
        return 2
    problems = check(argv[1], ALLOWED)
    for p in problems:
        print(p)
    if not problems:
        print(f"file_open_check: no raw file open outside io/ but the {len(ALLOWED)} allowed ones")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
