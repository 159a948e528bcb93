"""The house's rules, checked on the source: imports run one way (no circle; each stage of a
run imports only the stages before it, and the core never imports the studies), no module imports another's private names, no function is longer than
one reads at once, and nothing cites a file the repository does not have."""
import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "tsph"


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


# The package's rooms in the order a run flows through them (case -> particles -> solver ->
# observers -> analysis -> outputs, then the run that ties them, the studies and the command):
# a module imports its own room and the rooms before it, never one after.  The first row holds
# what every stage may read: the errors, the arch switch, the output folders, the wave maker's
# motion and wave theory, the typed result records.
STAGE_ORDER = [
    {"version", "errors", "arch", "folders", "wavemaker", "solitary", "result"},
    {"case"}, {"sph"}, {"layout"}, {"observe"}, {"analysis"}, {"output"}, {"estimate", "models"},
    {"simulation"}, {"studies"}, {"cli"}, {"tsph"},
]


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def test_each_stage_imports_only_the_stages_before_it():
    rank = {room: k for k, rooms in enumerate(STAGE_ORDER) for room in rooms}
    graph = import_graph()
    unplaced = sorted({_room(m) for m in graph} - set(rank))
    assert not unplaced, f"rooms not in STAGE_ORDER: {unplaced}"
    backwards = [(m, d) for m, deps in graph.items() for d in deps
                 if _room(m) != _room(d) and rank[_room(d)] >= rank[_room(m)] and rank[_room(m)] > 0]
    assert not backwards


def test_no_private_name_is_imported_from_another_module():
    """A leading underscore means "this module's own": another module that needs it needs a
    public name."""
    found = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                found += [f"{path.relative_to(ROOT)}: {a.name}" for a in node.names
                          if a.name.startswith("_") and not a.name.startswith("__")]
    assert not found


ALLOWED_PRIVATE = {"os._exit"}  # a forked child leaves without the parent's clean-up


def test_no_object_reaches_into_another_objects_private_members():
    """`x._name` only where x is self or cls, or `_name` is the module's own (a class of it)."""
    found = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        own = {n.name for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
        own |= {t.id for n in ast.walk(tree) if isinstance(n, (ast.Assign, ast.AnnAssign))
                for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                    and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))
                    and node.attr not in own and ast.unparse(node) not in ALLOWED_PRIVATE):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno} {ast.unparse(node)}")
    assert not found


MAX_FUNCTION_LINES = 90  # a function one can read at once; responsibility, not a count, splits modules


def test_functions_are_of_a_length_one_reads_at_once():
    long = [f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({node.end_lineno - node.lineno + 1} lines)"
            for path in PACKAGE.rglob("*.py") for node in ast.walk(ast.parse(path.read_text()))
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long


def test_nothing_cites_a_file_outside_the_repository():
    pattern = re.compile(r"PAPER\.md|TAICHI-FACTS|\.\./shared")
    files = [*PACKAGE.rglob("*.py"), *(PACKAGE / "cases").glob("*.toml"), ROOT / "README.md", *(ROOT / "docs").rglob("*.md")]
    cited = [str(p.relative_to(ROOT)) for p in files if pattern.search(p.read_text())]
    assert not cited
