#!/usr/bin/env python3
"""The layering of the libraries as a checked fact: what each folder's README says it may include.

Usage: layering_check.py SOURCE_DIR

For every folder that the top-level CMakeLists.txt adds (bench/ and tests/ apart: they may use
anything), this reads
  - the folder's CMakeLists.txt: each `refshape_NAME` target (add_library, add_executable for
    `refshape` itself), its sources (add_library, add_executable, target_sources), its public include
    roots (target_include_directories PUBLIC / INTERFACE) and what it links (target_link_libraries);
  - the folder's README.md: its "May include:" sentences. `May include: ...` is the rule of every
    target of the folder without one of its own; `` `refshape::NAME` may include: ... `` is NAME's
    own rule. The sentence runs to its first full stop (a '.' before a space or the line's end); every
    name written in backticks in it is allowed (`io` or `refshape::io` for a library of ours,
    `Eigen`, `yaml-cpp`, `Bullet`, ... for a third-party one: the table THIRD_PARTY below). Names
    after "in .cc files" are allowed in the target's .cc files only, not in its headers;
  - every .h/.cc file of the folder, and each of its #include lines: a "refshape/..." header is the
    library whose public include root holds it (a header named like another target's source, e.g.
    mesh_file.h beside src/mesh_file.cc, belongs to that target); <...> headers of a third-party
    library are named by THIRD_PARTY; any other <...> header is the standard library or POSIX,
    always allowed; "local.h" resolved beside the file or in a private include folder is the
    target's own.
A target may always include its own headers and those of its folder's other targets that its rule
lists. Every violation is printed as `file:line: ...` naming the include, the library it belongs to
and the rule (README file:line); a target linking a library its rule does not list is named with its
CMakeLists.txt line. Exit 0 when the tree keeps every rule, 1 otherwise (2: the check itself could
not run: a folder without a rule, an unknown link item).
"""
import os
import re
import sys

# Third-party libraries: a header path prefix (or exact name) -> the name a README writes.
THIRD_PARTY = [
    ("Eigen/", "Eigen"),
    ("yaml-cpp/", "yaml-cpp"),
    ("btBulletDynamicsCommon.h", "Bullet"),
    ("BulletDynamics/", "Bullet"),
    ("BulletCollision/", "Bullet"),
    ("LinearMath/", "Bullet"),
    ("urdf_model/", "urdfdom"),
    ("urdf_parser/", "urdfdom"),
    ("urdf_world/", "urdfdom"),
    ("console_bridge/", "urdfdom"),
    ("tinyxml.h", "TinyXML"),
    ("tinyxml2.h", "TinyXML"),
    ("assimp/", "assimp"),
    ("kdl/", "KDL"),
    ("zlib.h", "zlib"),
    ("png.h", "libpng"),
    ("GL/osmesa.h", "OSMesa"),
    ("EGL/", "EGL"),
    ("GL/", "OpenGL"),
    ("CLI/", "CLI11"),
    ("gtest/", "GoogleTest"),
    ("gmock/", "GoogleTest"),
    ("benchmark/", "benchmark"),
    ("mujoco/", "MuJoCo"),
    ("pybind11/", "pybind11"),
    ("Python.h", "Python"),
]

# target_link_libraries items -> the name a README writes; None: a build setting or the system.
LINK_ITEMS = {
    "Eigen3::Eigen": "Eigen",
    "yaml-cpp": "yaml-cpp",
    "PkgConfig::BULLET": "Bullet",
    "urdfdom::urdfdom_model": "urdfdom",
    "console_bridge::console_bridge": "urdfdom",
    "${REFSHAPE_TINYXML_LIBRARY}": "TinyXML",
    "assimp::assimp": "assimp",
    "PkgConfig::OROCOS_KDL": "KDL",
    "ZLIB::ZLIB": "zlib",
    "PkgConfig::LIBPNG": "libpng",
    "PkgConfig::OSMESA": "OSMesa",
    "OpenGL::EGL": "EGL",
    "OpenGL::OpenGL": "OpenGL",
    "CLI11::CLI11": "CLI11",
    "${REFSHAPE_MUJOCO_LIBRARY}": "MuJoCo",
    "refshape::warnings": None,
    "${CMAKE_DL_LIBS}": None,
    "Threads::Threads": None,
}
LINK_KEYWORDS = {"PUBLIC", "PRIVATE", "INTERFACE"}
SKIPPED_FOLDERS = {"bench", "tests"}


class CheckError(Exception):
    """The check itself cannot run (exit 2)."""


def strip_cmake_comments(text):
    return "\n".join(re.sub(r"(^|\s)#.*$", "", line) for line in text.split("\n"))


def cmake_commands(text, name):
    """(arguments, 1-based line) of every call of the CMake command `name`."""
    out = []
    for m in re.finditer(r"\b" + name + r"\s*\(", text):
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"(": 1, ")": -1}.get(text[i], 0)
            i += 1
        args = text[m.end():i - 1]
        out.append((args.split(), text.count("\n", 0, m.start()) + 1))
    return out


class Target:
    def __init__(self, name, folder):
        self.name = name          # "io" for refshape_io / refshape::io, "refshape" for the executable
        self.folder = folder      # "io"
        self.sources = []         # paths relative to the source dir
        self.roots = []           # public include roots, relative
        self.private_dirs = []    # private include folders, relative
        self.links = []           # (item, CMakeLists line)
        self.rule = None          # Rule


class Rule:
    def __init__(self, readme, line, text, allowed, cc_only):
        self.readme, self.line, self.text = readme, line, text
        self.allowed, self.cc_only = allowed, cc_only


def target_name(cmake_name):
    if cmake_name == "refshape":
        return "refshape"
    if cmake_name.startswith("refshape_"):
        return cmake_name[len("refshape_"):]
    return None


def read_targets(src, folder):
    path = os.path.join(src, folder, "CMakeLists.txt")
    text = strip_cmake_comments(open(path, encoding="utf-8").read())
    targets = {}

    def rel(arg):
        arg = arg.replace("${CMAKE_CURRENT_SOURCE_DIR}/", "").replace("${CMAKE_CURRENT_SOURCE_DIR}", ".")
        if "$" in arg or "/generated" in arg:
            return None
        return os.path.normpath(os.path.join(folder, arg))

    for command in ("add_library", "add_executable"):
        for args, _ in cmake_commands(text, command):
            name = target_name(args[0]) if args else None
            if name is None or "ALIAS" in args:
                continue
            t = targets.setdefault(name, Target(name, folder))
            t.sources += [p for p in map(rel, args[1:]) if p and p.endswith((".cc", ".h"))]
    for args, _ in cmake_commands(text, "target_sources"):
        t = targets.get(target_name(args[0]) or "")
        if t:
            t.sources += [p for p in map(rel, args[1:]) if p and p.endswith((".cc", ".h"))]
    for args, _ in cmake_commands(text, "target_include_directories"):
        t = targets.get(target_name(args[0]) or "")
        if not t:
            continue
        scope = "PUBLIC"
        for a in args[1:]:
            if a in LINK_KEYWORDS:
                scope = a
                continue
            p = rel(a)
            if p:
                (t.private_dirs if scope == "PRIVATE" else t.roots).append(p)
    for args, line in cmake_commands(text, "target_link_libraries"):
        t = targets.get(target_name(args[0]) or "")
        if t:
            t.links += [(a, line) for a in args[1:] if a not in LINK_KEYWORDS]
    return targets


RULE_RE = re.compile(r"(?:`refshape::([A-Za-z0-9_]+)`(?:\s*\([^)]*\))?\s+may include|(?<![A-Za-z`])May include):")


def sentence_end(text, start):
    m = re.compile(r"\.(\s|$)").search(text, start)
    return m.start() if m else len(text)


def read_rules(src, folder):
    """{target name or "": Rule} from the folder's README.md."""
    readme = os.path.join(folder, "README.md")
    path = os.path.join(src, readme)
    if not os.path.exists(path):
        return {}
    text = open(path, encoding="utf-8").read()
    rules = {}
    for m in RULE_RE.finditer(text):
        end = sentence_end(text, m.end())
        body = text[m.end():end]
        split = re.search(r"in (?:its |the )?\.cc files", body)
        public_part, cc_part = (body[:split.start()], body[split.start():]) if split else (body, "")
        names = lambda part: {n[len("refshape::"):] if n.startswith("refshape::") else n
                              for n in re.findall(r"`([^`]+)`", part)}
        rule = Rule(readme, text.count("\n", 0, m.start()) + 1, " ".join(text[m.start():end].split()) + ".",
                    names(public_part), names(cc_part))
        rules[m.group(1) or ""] = rule
    return rules


def third_party(header):
    for prefix, name in THIRD_PARTY:
        if header == prefix or (prefix.endswith("/") and header.startswith(prefix)):
            return name
    return None


def check(src):
    top = strip_cmake_comments(open(os.path.join(src, "CMakeLists.txt"), encoding="utf-8").read())
    folders = [args[0] for args, _ in cmake_commands(top, "add_subdirectory")
               if args and args[0] not in SKIPPED_FOLDERS]
    targets = {}
    for folder in folders:
        folder_targets = read_targets(src, folder)
        rules = read_rules(src, folder)
        for name, t in folder_targets.items():
            t.rule = rules.get(name) or rules.get("")
            if t.rule is None:
                raise CheckError(f"{folder}/README.md: no \"May include:\" rule for refshape::{name} "
                                 f"(a line `May include: ...` or `` `refshape::{name}` may include: ... ``)")
        for name in rules:
            if name and name not in folder_targets:
                raise CheckError(f"{folder}/README.md:{rules[name].line}: a rule for refshape::{name}, "
                                 f"which {folder}/CMakeLists.txt does not define")
        targets.update(folder_targets)

    # Which target a header belongs to: its include root's, unless another target of the same
    # folder has a source of the same stem.
    roots = sorted(((root, t) for t in targets.values() for root in t.roots), key=lambda rt: -len(rt[0]))

    def owner_of_header(relpath):
        for root, t in roots:
            candidate = os.path.join(root, relpath)
            if os.path.isfile(os.path.join(src, candidate)):
                stem = os.path.splitext(os.path.basename(relpath))[0]
                for other in targets.values():
                    if other.folder == t.folder and other is not t and any(
                            os.path.splitext(os.path.basename(s))[0] == stem for s in other.sources):
                        return other, candidate
                return t, candidate
        return None, None

    def owner_of_file(relpath):
        best, best_len = None, -1
        for t in targets.values():
            if relpath in t.sources:
                return t
        for t in targets.values():
            for d in t.roots + t.private_dirs + [os.path.dirname(s) for s in t.sources]:
                if (relpath + "/").startswith(d.rstrip("/") + "/") and len(d) > best_len:
                    best, best_len = t, len(d)
        return best

    violations = []

    def allowed(t, name, is_cc):
        return name == t.name or name in t.rule.allowed or (is_cc and name in t.rule.cc_only)

    def describe(t):
        return f"refshape::{t.name}" if t.name != "refshape" else "the refshape executable"

    include_re = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
    for folder in folders:
        for dirpath, _, files in os.walk(os.path.join(src, folder)):
            for f in sorted(files):
                if not f.endswith((".h", ".cc")):
                    continue
                relpath = os.path.relpath(os.path.join(dirpath, f), src)
                t = owner_of_file(relpath)
                if t is None:
                    continue
                is_cc = f.endswith(".cc")
                for n, line in enumerate(open(os.path.join(src, relpath), encoding="utf-8"), 1):
                    m = include_re.match(line)
                    if not m:
                        continue
                    kind, header = m.groups()
                    if header.startswith("refshape/"):
                        owner, _ = owner_of_header(header)
                        if owner is None:
                            violations.append(f"{relpath}:{n}: #include {kind}{header}: no library of "
                                              f"the tree holds this header")
                            continue
                        name = owner.name
                    elif kind == '"' and (
                            os.path.isfile(os.path.join(src, os.path.dirname(relpath), header)) or
                            any(os.path.isfile(os.path.join(src, d, header)) for d in t.private_dirs)):
                        continue  # the target's own private header
                    else:
                        name = third_party(header)
                        if name is None:
                            continue  # the standard library, POSIX, or a generated header
                    if not allowed(t, name, is_cc):
                        where = " (only its .cc files may)" if name in t.rule.cc_only else ""
                        violations.append(
                            f"{relpath}:{n}: #include {kind}{header}{'>' if kind == '<' else kind} is "
                            f"`{name}`, which {describe(t)} may not include{where}: "
                            f"{t.rule.readme}:{t.rule.line}: {t.rule.text}")

    for t in targets.values():
        for item, line in t.links:
            if item.startswith("refshape::") and item not in LINK_ITEMS:
                name = item[len("refshape::"):]
            elif item in LINK_ITEMS:
                name = LINK_ITEMS[item]
                if name is None:
                    continue
            elif item.startswith("$<") or item.startswith("-"):
                continue
            else:
                raise CheckError(f"{t.folder}/CMakeLists.txt:{line}: link item {item} of "
                                 f"refshape_{t.name} is not in the checker's table (LINK_ITEMS)")
            if not allowed(t, name, True):
                violations.append(f"{t.folder}/CMakeLists.txt:{line}: {describe(t)} links {item} "
                                  f"(`{name}`), which its rule does not allow: "
                                  f"{t.rule.readme}:{t.rule.line}: {t.rule.text}")
    return violations


def main(argv):
    if len(argv) != 2:
        print("usage: layering_check.py SOURCE_DIR", file=sys.stderr)
        return 2
    try:
        violations = check(argv[1])
    except CheckError as e:
        print(f"layering_check: {e}", file=sys.stderr)
        return 2
    for v in violations:
        print(v)
    if violations:
        print(f"layering_check: {len(violations)} violation(s) of the READMEs' \"May include\" rules",
              file=sys.stderr)
        return 1
    print("layering_check: every folder keeps its README's \"May include\" rule")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
