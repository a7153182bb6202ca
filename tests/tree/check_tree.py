#!/usr/bin/env python3
"""The target graph as CMake states it (build/vigil-target-graph.txt, written at configure time
by the top-level CMakeLists.txt) against docs/architecture.md and the product/harness rule.

  check_tree.py docs GRAPH ARCHITECTURE_MD     the docs' graph block is the build's graph
  check_tree.py write GRAPH ARCHITECTURE_MD    rewrites that block from the build's graph
  check_tree.py harness GRAPH KNOWN_LINKS      no product target links a harness target, except
                                               the listed known links (each must still exist)
Exit status 0 when the check holds, 1 when it does not, 2 on a missing or malformed input.
"""
import sys

BEGIN = "<!-- target-graph: generated from the build (tests/tree/check_tree.py write) -->"
END = "<!-- end target-graph -->"


def fail_input(msg):
    print(f"check_tree: {msg}", file=sys.stderr)
    sys.exit(2)


def read_text(path):
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        fail_input(f"{path}: {e.strerror}")


def numbered_lines(path, comment=None):
    """(line number, line) of the file's non-blank lines, comments cut off."""
    for n, line in enumerate(read_text(path).splitlines(), 1):
        if comment:
            line = line.split(comment, 1)[0]
        if line.strip():
            yield n, line


def read_graph(path):
    """{target: (kind, folder, [deps])} from the build's graph file."""
    graph = {}
    for n, line in numbered_lines(path):
        left, sep, right = line.partition("->")
        fields = left.split()
        if not sep or len(fields) != 3:
            fail_input(f"{path}:{n}: expected '<target> <kind> <folder> -> <deps>', got '{line}'")
        name, kind, folder = fields
        if kind not in ("product", "harness", "test"):
            fail_input(f"{path}:{n}: kind '{kind}' is not product, harness or test")
        graph[name] = (kind, folder, right.split())
    if not graph:
        fail_input(f"{path}: no targets")
    return graph


def render(graph):
    """The docs block: product and harness targets (tests left out), one line each."""
    rows = sorted((k, f, n, d) for n, (k, f, d) in graph.items() if k != "test")
    wn = max(len(r[2]) for r in rows)
    wf = max(len(r[1]) for r in rows)
    out = ["```"]
    for kind, folder, name, deps in rows:
        out.append(f"{kind:<8} {folder:<{wf}} {name:<{wn}} -> {', '.join(deps) if deps else '-'}".rstrip())
    out.append("```")
    return "\n".join(out)


def split_docs(path):
    text = read_text(path)
    b, e = text.find(BEGIN), text.find(END)
    if b < 0 or e < b:
        fail_input(f"{path}: no block between '{BEGIN}' and '{END}'")
    return text[: b + len(BEGIN)], text[b + len(BEGIN) : e].strip("\n"), text[e:]


def check_docs(graph_path, docs_path):
    want = render(read_graph(graph_path))
    _, have, _ = split_docs(docs_path)
    if have == want:
        return 0
    print(f"{docs_path}: the target graph differs from the build's ({graph_path}).", file=sys.stderr)
    hl, wl = have.splitlines(), want.splitlines()
    for line in wl:
        if line not in hl:
            print(f"  missing in the docs: {line}", file=sys.stderr)
    for line in hl:
        if line not in wl:
            print(f"  not in the build:    {line}", file=sys.stderr)
    print("Regenerate: python3 tests/tree/check_tree.py write build/vigil-target-graph.txt "
          "docs/architecture.md", file=sys.stderr)
    return 1


def write_docs(graph_path, docs_path):
    head, _, tail = split_docs(docs_path)
    with open(docs_path, "w", encoding="utf-8") as f:
        f.write(head + "\n" + render(read_graph(graph_path)) + "\n" + tail)
    return 0


def read_known(path):
    """{(product, harness): why} from the known-links list ('#' starts a comment)."""
    known = {}
    for n, line in numbered_lines(path, comment="#"):
        parts = line.strip().split(None, 2)
        if len(parts) < 3:
            fail_input(f"{path}:{n}: expected '<product target> <harness target> <why>'")
        known[(parts[0], parts[1])] = parts[2]
    return known


def check_harness(graph_path, known_path):
    graph = read_graph(graph_path)
    known = read_known(known_path)
    bad = 0
    found = set()
    for name, (kind, folder, deps) in sorted(graph.items()):
        if kind != "product":
            continue
        for d in deps:
            if d not in graph:
                continue
            if graph[d][0] == "harness":
                if (name, d) in known:
                    found.add((name, d))
                    continue
                print(f"product target {name} ({folder}) links harness target {d} ({graph[d][1]})",
                      file=sys.stderr)
                bad += 1
            elif graph[d][0] == "test":
                print(f"product target {name} ({folder}) links test target {d}", file=sys.stderr)
                bad += 1
    for (p, h), why in sorted(known.items()):
        if (p, h) not in found:
            where = "" if p in graph else " (no such target)"
            print(f"{known_path}: {p} -> {h} no longer exists{where}: remove it from the list",
                  file=sys.stderr)
            bad += 1
        else:
            print(f"known exception: {p} -> {h}: {why}")
    return 1 if bad else 0


def main(argv):
    if len(argv) != 4 or argv[1] not in ("docs", "write", "harness"):
        print(__doc__, file=sys.stderr)
        return 2
    return {"docs": check_docs, "write": write_docs, "harness": check_harness}[argv[1]](argv[2], argv[3])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
