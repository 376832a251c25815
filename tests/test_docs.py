"""The documentation builds with warnings as errors, its gallery runs, its references come
from the code, and every code block in it runs (Python, shell) or is checked (TOML)."""

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "_build" not in p.parts
               and "auto_gallery" not in p.parts)
README = (ROOT / "README.md").read_text()


def _blocks(path):
    """(language, body) of every fenced block of a page, in order; directives excluded."""
    return [(info.split(" ")[0], body) for info, body in
            re.findall(r"^```([^\n]*)\n(.*?)^```[ \t]*$", path.read_text(),
                       flags=re.S | re.M)
            if not info.startswith("{")]


def _shell_lines(body):
    return [line.split("  #")[0].strip() for line in body.splitlines() if line.strip()]


def _readme_lines():
    return {line for lang, body in re.findall(r"```(\w*)\n(.*?)```", README, flags=re.S)
            if lang in ("", "shell") for line in _shell_lines(body)}


#: the command that builds the documentation, as the README states it
BUILD = "python -m sphinx -W --keep-going docs docs/_build/html"


def test_the_readme_says_how_to_build_the_docs():
    assert f"pip install -e '.[docs]' && {BUILD}" in README


def _site(tmp_path_factory):
    """Build the docs from a copy of docs/ (the gallery writes beside its sources), with
    the README's command, into a fresh directory."""
    work = tmp_path_factory.mktemp("docs")
    shutil.copytree(DOCS, work / "docs", ignore=shutil.ignore_patterns(
        "_build", "auto_gallery", "sg_execution_times.rst", "__pycache__"))
    for name in ("ARCHITECTURE.md", "CHANGELOG.md", "README.md"):
        shutil.copy(ROOT / name, work / name)
    args = shlex.split(BUILD)
    p = subprocess.run([sys.executable, *args[1:]], cwd=work, capture_output=True,
                       text=True, timeout=900, env={**os.environ, "MPLBACKEND": "Agg"})
    assert p.returncode == 0, (p.stdout[-3000:], p.stderr[-3000:])
    return work / "docs" / "_build" / "html", p


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    return _site(tmp_path_factory)


def test_the_docs_build_without_a_warning(site):
    html, p = site
    assert "WARNING" not in p.stderr and "ERROR" not in p.stderr, p.stderr[-3000:]
    for page in ("index", "getting-started", "reference/toml", "reference/cli",
                 "reference/api", "architecture", "changelog", "auto_gallery/index",
                 *(f"guide/{p.stem}" for p in (DOCS / "guide").glob("*.md"))):
        assert (html / f"{page}.html").is_file(), page


def test_every_gallery_example_ran_and_drew_its_figure(site):
    html, _ = site
    examples = sorted((DOCS / "gallery").glob("plot_*.py"))
    assert len(examples) >= 5
    images = html / "_images"
    for example in examples:
        drawn = list(images.glob(f"sphx_glr_{example.stem}_*.png"))
        assert drawn, example.name
        assert all(p.stat().st_size > 10_000 for p in drawn), example.name
        page = (html / "auto_gallery" / f"{example.stem}.html").read_text()
        assert "Traceback" not in page


def test_the_references_are_generated_from_the_code(site):
    from granchain.cli import app  # noqa: F401  (the CLI pages need it)
    from granchain.config import parameter_reference

    html, _ = site
    toml = (html / "reference" / "toml.html").read_text()
    for p in parameter_reference():
        assert f"<span class=\"pre\">{p.key}</span>" in toml, p.key
    cli = (html / "reference" / "cli.html").read_text()
    assert "--checkpoint-every" in cli and "--ensemble-csv" in cli
    api = (html / "reference" / "api.html").read_text()
    for name in ("granchain.simulate", "granchain.config.Chain", "granchain.result.Result",
                 "granchain.chaos.lyapunov_exponent", "granchain.contact.HertzContact"):
        assert f'id="{name}"' in api, name


def test_the_architecture_page_is_architecture_md(site):
    html, _ = site
    page = (html / "architecture.html").read_text()
    assert "How to add" in page and "run_segment" in page


def _runnable(page):
    return any(lang in ("python", "", "shell") for lang, _ in _blocks(page))


@pytest.mark.parametrize("page", [p for p in PAGES if _runnable(p)],
                         ids=lambda p: str(p.relative_to(DOCS)))
def test_every_code_block_of_a_page_runs(page, tmp_path, monkeypatch):
    """A page's Python blocks run in order in one namespace, as a reader would paste them,
    in a directory holding the examples, and its shell lines in the same order; a shell
    line that the README has too is run by tests/test_readme.py instead."""
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__docs__"}
    readme = _readme_lines()
    for lang, body in _blocks(page):
        if lang == "python":
            exec(compile(body, page.name, "exec"), namespace)
        elif lang in ("", "shell"):
            for line in _shell_lines(body):
                if line not in readme:
                    _run_shell_line(line, tmp_path)


def _run_shell_line(line, cwd):
    args = shlex.split(line)
    assert args[0] == "granchain", f"a docs shell line the README does not run: {line}"
    p = subprocess.run([sys.executable, "-m", "granchain.cli", *args[1:]], cwd=cwd,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, (line, p.stderr[-2000:])


@pytest.mark.parametrize("page", [p for p in PAGES if any(lang == "toml" for lang, _ in
                                                          _blocks(p))],
                         ids=lambda p: str(p.relative_to(DOCS)))
def test_every_toml_block_is_a_valid_configuration(page, tmp_path):
    from granchain.config import load_config
    from granchain.sweep import load_sweep

    for j, (lang, body) in enumerate(_blocks(page)):
        if lang != "toml":
            continue
        path = tmp_path / f"block{j}.toml"
        path.write_text(body)
        if re.search(r"^\[sweep\]", body, flags=re.M):
            assert load_sweep(path).points
        else:
            load_config(path).chain.model()


def test_every_page_is_in_the_table_of_contents():
    index = (DOCS / "index.md").read_text()
    for page in PAGES:
        name = str(page.relative_to(DOCS).with_suffix(""))
        if name != "index":
            assert name in index, name


def _modules_with_examples():
    src = ROOT / "src"
    return sorted(".".join(p.relative_to(src).with_suffix("").parts).removesuffix(".__init__")
                  for p in (src / "granchain").rglob("*.py") if ">>>" in p.read_text())


@pytest.mark.parametrize("name", _modules_with_examples())
def test_the_docstring_examples_run(name):
    """The examples in docstrings, which the API reference shows, run as doctests."""
    import doctest
    import importlib

    failed, attempted = doctest.testmod(importlib.import_module(name), report=True,
                                        optionflags=doctest.ELLIPSIS)
    assert attempted and not failed


def _public_functions():
    """(qualified name, function) of every public function and method the API reference
    shows: the modules outside the kernel layer, what each exports."""
    import importlib
    import inspect
    import pkgutil

    import granchain

    for info in pkgutil.walk_packages(granchain.__path__, "granchain."):
        if "_kernels" in info.name or info.name.rsplit(".", 1)[-1].startswith("_"):
            continue
        module = importlib.import_module(info.name)
        names = getattr(module, "__all__", None) or [n for n in dir(module)
                                                      if not n.startswith("_")]
        for name in names:
            obj = getattr(module, name, None)
            if getattr(obj, "__module__", None) != info.name:
                continue  # imported from elsewhere: checked where it is defined
            if inspect.isfunction(obj):
                yield f"{info.name}.{name}", obj
            elif inspect.isclass(obj):
                for attr, f in vars(obj).items():
                    if not attr.startswith("_") and inspect.isfunction(f):
                        yield f"{info.name}.{name}.{attr}", f


def test_every_public_function_documents_each_parameter_in_its_args():
    # one docstring style (Google): each parameter named in Args, which the reference
    # renders as its parameter list. The CLI commands are documented by their options,
    # which --help shows; their docstrings are the commands' help text
    import inspect

    undocumented = []
    for name, f in _public_functions():
        if name.startswith("granchain.cli."):
            continue
        params = [p.name for p in inspect.signature(f).parameters.values()
                  if p.name not in ("self", "cls")
                  and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        doc = inspect.getdoc(f) or ""
        args = re.search(r"^Args:\n((?:    .*\n?|\n)*)", doc, flags=re.M)
        named = set(re.findall(r"^    (\w+)(?: \(.*?\))?:", args.group(1), flags=re.M)
                    ) if args else set()
        missing = [p for p in params if p not in named]
        if missing:
            undocumented.append(f"{name}: {', '.join(missing)}")
    assert not undocumented, undocumented
