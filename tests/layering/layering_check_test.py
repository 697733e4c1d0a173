#!/usr/bin/env python3
"""The layering checker (layering_check.py) on small trees it writes itself: a clean tree passes, and
each planted violation (a forbidden include in a .cc file and in a header, a header-only-in-.cc
library in a header, a forbidden link, a folder without a rule) fails naming the file and line, the
include and the rule."""
import os
import subprocess
import sys
import tempfile
import unittest

CHECKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "layering_check.py")


def write(root, rel, text):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def make_tree(root):
    write(root, "CMakeLists.txt", "add_subdirectory(low)\nadd_subdirectory(high)\nadd_subdirectory(tests)\n")
    write(root, "low/CMakeLists.txt",
          "add_library(refshape_low src/low.cc)\n"
          "add_library(refshape::low ALIAS refshape_low)\n"
          "target_include_directories(refshape_low PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)\n"
          "target_link_libraries(refshape_low PUBLIC Eigen3::Eigen PRIVATE refshape::warnings)\n")
    write(root, "low/README.md",
          "# low/\n\nMay include: `Eigen`, and in .cc files `zlib` (checksums). Nothing else.\n")
    write(root, "low/include/refshape/low/low.h", "#pragma once\n#include <vector>\n#include <Eigen/Core>\n")
    write(root, "low/src/low.cc", '#include "refshape/low/low.h"\n\n#include <zlib.h>\n#include <cmath>\n')
    write(root, "high/CMakeLists.txt",
          "add_library(refshape_high src/high.cc)\n"
          "target_include_directories(refshape_high PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)\n"
          "target_link_libraries(refshape_high PUBLIC refshape::low PRIVATE yaml-cpp)\n"
          "add_library(refshape_high_extra src/extra.cc)\n"
          "target_link_libraries(refshape_high_extra PRIVATE refshape::high)\n")
    write(root, "high/README.md",
          "# high/\n\nMay include: `low`, `yaml-cpp`.\n"
          "`refshape::high_extra` (the extra part) may include: `high`, `low`.\n")
    write(root, "high/include/refshape/high/high.h", '#pragma once\n#include "refshape/low/low.h"\n')
    write(root, "high/src/high.cc",
          '#include "refshape/high/high.h"\n#include "private.h"\n#include <yaml-cpp/yaml.h>\n')
    write(root, "high/src/private.h", "#pragma once\n")
    write(root, "high/src/extra.cc", '#include "refshape/high/high.h"\n')
    # tests/ may include anything.
    write(root, "tests/CMakeLists.txt", "")
    write(root, "tests/x_test.cc", '#include "refshape/high/high.h"\n#include <gtest/gtest.h>\n')


def run(root):
    p = subprocess.run([sys.executable, CHECKER, root], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


class LayeringCheck(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name
        make_tree(self.root)

    def tearDown(self):
        self.tmp.cleanup()

    def append(self, rel, text):
        with open(os.path.join(self.root, rel), "a", encoding="utf-8") as f:
            f.write(text)

    def test_clean_tree_passes(self):
        code, out, err = run(self.root)
        self.assertEqual(code, 0, out + err)

    def test_upward_include_in_a_cc_file_names_file_line_include_and_rule(self):
        self.append("low/src/low.cc", '#include "refshape/high/high.h"\n')
        code, out, _ = run(self.root)
        self.assertEqual(code, 1, out)
        self.assertIn('low/src/low.cc:5: #include "refshape/high/high.h" is `high`, which refshape::low '
                      "may not include: low/README.md:3: May include: `Eigen`, and in .cc files `zlib` "
                      "(checksums).", out)
        self.assertEqual(len(out.strip().splitlines()), 1, out)

    def test_third_party_include_outside_the_rule_fails(self):
        self.append("low/include/refshape/low/low.h", "#include <btBulletDynamicsCommon.h>\n")
        code, out, _ = run(self.root)
        self.assertEqual(code, 1, out)
        self.assertIn("low/include/refshape/low/low.h:4: #include <btBulletDynamicsCommon.h> is `Bullet`",
                      out)

    def test_a_cc_only_library_in_a_header_fails(self):
        self.append("low/include/refshape/low/low.h", "#include <zlib.h>\n")
        code, out, _ = run(self.root)
        self.assertEqual(code, 1, out)
        self.assertIn("low/include/refshape/low/low.h:4: #include <zlib.h> is `zlib`, which refshape::low "
                      "may not include (only its .cc files may)", out)

    def test_a_target_with_its_own_rule_is_held_to_it(self):
        self.append("high/src/extra.cc", "#include <yaml-cpp/yaml.h>\n")  # allowed to high, not extra
        code, out, _ = run(self.root)
        self.assertEqual(code, 1, out)
        self.assertIn("high/src/extra.cc:2: #include <yaml-cpp/yaml.h> is `yaml-cpp`, which "
                      "refshape::high_extra may not include: high/README.md:4:", out)

    def test_a_forbidden_link_names_the_cmake_line(self):
        self.append("low/CMakeLists.txt", "target_link_libraries(refshape_low PRIVATE refshape::high)\n")
        code, out, _ = run(self.root)
        self.assertEqual(code, 1, out)
        self.assertIn("low/CMakeLists.txt:5: refshape::low links refshape::high (`high`), which its rule "
                      "does not allow", out)

    def test_a_folder_without_a_rule_cannot_be_checked(self):
        write(self.root, "low/README.md", "# low/\n\nNo rule here.\n")
        code, _, err = run(self.root)
        self.assertEqual(code, 2, err)
        self.assertIn('low/README.md: no "May include:" rule for refshape::low', err)

    def test_an_unknown_link_item_cannot_be_checked(self):
        self.append("low/CMakeLists.txt", "target_link_libraries(refshape_low PRIVATE Foo::Bar)\n")
        code, _, err = run(self.root)
        self.assertEqual(code, 2, err)
        self.assertIn("link item Foo::Bar of refshape_low is not in the checker's table", err)

    def test_tests_folder_may_include_anything(self):
        self.append("tests/x_test.cc", '#include "refshape/low/low.h"\n#include <btBulletDynamicsCommon.h>\n')
        code, out, err = run(self.root)
        self.assertEqual(code, 0, out + err)


if __name__ == "__main__":
    unittest.main()
