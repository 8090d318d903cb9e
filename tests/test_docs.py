"""The README and docs/*.md: every relative link resolves, and the README's first screen holds.

A link ``[text](path#anchor)`` (or an image) between the Markdown files must name a file that
exists, and its ``#anchor`` a heading of that file, slugged as code-hosting sites do (lower
case, punctuation other than ``-`` and ``_`` dropped, spaces to ``-``, a repeated heading
suffixed ``-1``, ``-2`` ...).  Links inside code blocks and to web addresses are not checked.
"""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def _prose(text):
    """The lines of ``text`` outside fenced code blocks."""
    lines, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if not fenced:
            lines.append(line)
    return lines


def slug(heading):
    """The anchor a code-hosting site gives a Markdown heading's text."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path):
    seen, result = {}, set()
    for line in _prose(path.read_text(encoding="utf-8")):
        match = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if match:
            base = slug(match.group(1))
            n = seen.get(base, 0)
            seen[base] = n + 1
            result.add(base if n == 0 else f"{base}-{n}")
    return result


def links(path):
    found = []
    for line in _prose(path.read_text(encoding="utf-8")):
        line = re.sub(r"`[^`]*`", "", line)  # inline code holds no links
        found += [m.group(1) for m in LINK.finditer(line)]
    return [t for t in found if not re.match(r"^[a-z][a-z0-9+.-]*:", t)]  # web addresses, mailto:


def test_the_slugs_are_the_hosting_sites():
    assert slug("Design pressures: EN 1991-4 and slice equilibrium") == "design-pressures-en-1991-4-and-slice-equilibrium"
    assert slug("`field.vtu` and `disc.vtu` (ParaView)") == "fieldvtu-and-discvtu-paraview"
    assert slug("`granflow hopper`") == "granflow-hopper"


def test_there_are_pages_and_links():
    assert len(PAGES) >= 10
    assert sum(len(links(p)) for p in PAGES) >= 30


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_relative_link_resolves(page):
    broken = []
    for target in links(page):
        path, _, anchor = target.partition("#")
        file = (page.parent / path).resolve() if path else page
        if not file.exists():
            broken.append(f"{target}: no file {file.relative_to(ROOT) if file.is_relative_to(ROOT) else file}")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            broken.append(f"{target}: no heading #{anchor} in {file.name}")
    assert not broken, f"{page.name}: " + "; ".join(broken)


def test_the_broken_link_check_can_fail(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n[ok](#title) [bad](#no-such-heading) [gone](missing.md)\n")
    assert links(page) == ["#title", "#no-such-heading", "missing.md"]
    assert anchors(page) == {"title"}


def test_the_readme_starts_with_the_set_up_commands_ci_runs():
    """The README's first code block: a virtual environment, then the command that installs and
    runs ``granflow hopper`` and the one that installs and runs the tests, which is the command
    .ci/run runs."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    first = re.search(r"```bash\n(.*?)```", readme, flags=re.S).group(1).splitlines()
    assert first[0].startswith("python3 -m venv ")
    assert first[1].startswith("pip install . && granflow hopper")
    assert first[2].startswith('pip install ".[test]" && python -m pytest -q -n auto')
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert 'python -m pip install --quiet ".[test]"' in ci and "\npython -m pytest -q -n auto\n" in ci


def test_the_readme_fits_on_a_screen():
    assert len((ROOT / "README.md").read_text(encoding="utf-8").splitlines()) <= 60


def test_the_readme_python_example_and_command_line_run(tmp_path):
    """The README's Python example and its command line, as written, in a fresh folder."""
    import shlex
    import subprocess
    import sys

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    example = re.search(r"```python\n(.*?)```", readme, flags=re.S).group(1)
    assert len(example.strip().splitlines()) == 5
    done = subprocess.run([sys.executable, "-c", example], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "9 lines" in done.stdout and (tmp_path / "results" / "wall.csv").is_file()
    command = re.findall(r"```bash\n(.*?)```", readme, flags=re.S)[1].strip()
    args = shlex.split(command)
    assert args[0] == "granflow" and len(command.splitlines()) == 1
    done = subprocess.run([sys.executable, "-m", "granflow", *args[1:]], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    out = args[args.index("--out") + 1]
    assert (tmp_path / out / "summary.json").is_file()


def _imports():
    """``{module: set of granflow modules it imports}`` for the modules of ``src/granflow`` and its
    subpackages (``silo.solve``; a subpackage's ``__init__`` is the subpackage, ``silo``)."""
    import ast

    package = ROOT / "src" / "granflow"
    paths = sorted(package.rglob("*.py"))
    modules = {}
    for path in paths:
        parts = list(path.relative_to(package).with_suffix("").parts)
        if parts[-1] == "__init__" and len(parts) > 1:
            parts = parts[:-1]
        modules[path] = ".".join(parts)
    known = set(modules.values())

    def resolve(parts):
        # the longest known module that the dotted name starts with (a name imported from a module
        # is that module's)
        for n in range(len(parts), 0, -1):
            if ".".join(parts[:n]) in known:
                return ".".join(parts[:n])
        return parts[0]

    found = {}
    for path, name in modules.items():
        base = list(path.relative_to(package).parent.parts)  # the package the module is in
        names = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level >= 1:
                where = base[:len(base) - (node.level - 1)] + (node.module.split(".") if node.module else [])
                names |= {resolve(where + [a.name]) for a in node.names}
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("granflow."):
                names |= {resolve(node.module.split(".")[1:] + [a.name]) for a in node.names}
        found[name] = names - {name}
    return found


def test_the_architecture_diagram_draws_the_imports():
    """docs/architecture.md's Mermaid diagram: one node per module (``errors``, ``_version`` and
    ``__main__`` left out, as the page says) and an arrow ``A --> B`` exactly where ``A``
    imports ``B``."""
    page = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    diagram = re.search(r"```mermaid\n(.*?)```", page, flags=re.S).group(1)
    module = {"package": "__init__", "workers": "_workers", "first_run": "_first_run", "overlap": "_overlap",
              "files": "_files", "ranges": "_ranges", "buckets": "_buckets"}
    subpackages = [p.name for p in (ROOT / "src" / "granflow").iterdir() if (p / "__init__.py").is_file()]

    def name(node_id):
        # a subpackage's module ``silo.solve`` is drawn as the node ``silo_solve``
        for sub in subpackages:
            if node_id.startswith(sub + "_"):
                return sub + "." + node_id[len(sub) + 1:]
        return module.get(node_id, node_id)

    nodes = {name(n) for n in re.findall(r"^\s+(\w+)\[\"", diagram, flags=re.M)}
    left_out = {"errors", "_version", "__main__"}
    imports = _imports()
    assert nodes == set(imports) - left_out
    drawn = set()
    for source, targets in re.findall(r"^\s+(\w+) --> (.+)$", diagram, flags=re.M):
        drawn |= {(name(source), name(t.strip())) for t in targets.split("&")}
    actual = {(a, b) for a, bs in imports.items() for b in bs if a in nodes and b in nodes}
    assert drawn == actual, f"not imports: {sorted(drawn - actual)}; not drawn: {sorted(actual - drawn)}"
