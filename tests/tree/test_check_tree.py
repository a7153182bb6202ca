#!/usr/bin/env python3
"""check_tree.py on made-up graphs: each rule fails when broken (so its pass means something)."""
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "check_tree.py")
BEGIN = "<!-- target-graph: generated from the build (tests/tree/check_tree.py write) -->"
END = "<!-- end target-graph -->"

GRAPH = """vigil_core product common/core -> 
vigil_geometry product common/geometry -> vigil_core
vigil_harness_sim harness sim_controller -> vigil_geometry
test_geometry test tests/common/geometry -> vigil_geometry vigil_harness_sim
"""


class CheckTree(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.addCleanup(self.dir.cleanup)

    def file(self, name, text):
        path = os.path.join(self.dir.name, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    def run_check(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)

    def test_harness_rule_holds_and_breaks(self):
        known = self.file("known.txt", "# none\n")
        self.assertEqual(self.run_check("harness", self.file("g.txt", GRAPH), known).returncode, 0)
        bad = GRAPH.replace("vigil_geometry product common/geometry -> vigil_core",
                            "vigil_geometry product common/geometry -> vigil_core vigil_harness_sim")
        r = self.run_check("harness", self.file("bad.txt", bad), known)
        self.assertEqual(r.returncode, 1)
        self.assertIn("vigil_geometry (common/geometry) links harness target vigil_harness_sim", r.stderr)
        listed = self.file("listed.txt", "vigil_geometry vigil_harness_sim  a reason\n")
        self.assertEqual(self.run_check("harness", self.file("bad2.txt", bad), listed).returncode, 0)
        r = self.run_check("harness", self.file("g2.txt", GRAPH), listed)
        self.assertEqual(r.returncode, 1, "a listed link that no longer exists fails")
        self.assertIn("no longer exists", r.stderr)

    def test_docs_block_matches_and_differs(self):
        graph = self.file("g.txt", GRAPH)
        docs = self.file("a.md", f"# A\n\n{BEGIN}\nstale\n{END}\n\nafter\n")
        self.assertEqual(self.run_check("docs", graph, docs).returncode, 1)
        self.assertEqual(self.run_check("write", graph, docs).returncode, 0)
        self.assertEqual(self.run_check("docs", graph, docs).returncode, 0)
        with open(docs, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("vigil_geometry    -> vigil_core", text)
        self.assertNotIn("test_geometry", text, "tests are left out of the docs block")
        self.assertTrue(text.endswith(f"{END}\n\nafter\n"))
        changed = self.file("g3.txt", GRAPH.replace("-> vigil_core\n", "-> \n"))
        r = self.run_check("docs", changed, docs)
        self.assertEqual(r.returncode, 1)
        self.assertIn("missing in the docs", r.stderr)

    def test_bad_input_is_an_error(self):
        docs = self.file("a.md", f"{BEGIN}\n{END}\n")
        r = self.run_check("docs", self.file("g.txt", "one two\n"), docs)
        self.assertEqual(r.returncode, 2)
        self.assertIn("g.txt:1:", r.stderr)
        r = self.run_check("docs", os.path.join(self.dir.name, "missing.txt"), docs)
        self.assertEqual(r.returncode, 2)
        r = self.run_check("docs", self.file("g2.txt", GRAPH), self.file("b.md", "no block\n"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("no block", r.stderr)


if __name__ == "__main__":
    unittest.main()
