"""The house's rules, checked on the source: imports run one way (no circle; the core never
imports the studies), no module grows past ~450 lines, and nothing cites a file the repository
does not have."""
import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "tsph"
MAX_LINES = 450


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (relative imports, at any depth in the file)."""
    modules = {_module(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                targets = [".".join(base + [node.module])] if node.module else [".".join(base + [a.name]) for a in node.names]
                for t in targets:
                    while t and t not in modules:
                        t = t.rsplit(".", 1)[0] if "." in t else ""
                    if t and t != name:
                        deps.add(t)
        graph[name] = deps
    return graph


def test_no_import_circle_and_the_core_never_imports_the_studies():
    graph = import_graph()
    state: dict[str, int] = {}

    def visit(m, path):
        state[m] = 1
        for d in sorted(graph[m]):
            assert state.get(d) != 1, "import circle: " + " -> ".join(path + [d])
            if d not in state:
                visit(d, path + [d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    core = [m for m in graph if not m.startswith(("tsph.studies", "tsph.cli"))]
    assert not [(m, d) for m in core for d in graph[m] if d.startswith("tsph.studies")]


def test_no_module_over_450_lines():
    long = {str(p.relative_to(ROOT)): n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long


def test_nothing_cites_a_file_outside_the_repository():
    pattern = re.compile(r"PAPER\.md|TAICHI-FACTS|\.\./shared")
    files = [*PACKAGE.rglob("*.py"), *(PACKAGE / "cases").glob("*.toml"), ROOT / "README.md", *(ROOT / "docs").rglob("*.md")]
    cited = [str(p.relative_to(ROOT)) for p in files if pattern.search(p.read_text())]
    assert not cited
