"""The documentation site (mkdocs.yml: the guides in docs/ and the API reference generated from
the docstrings by mkdocstrings) builds without a warning (--strict), and its API pages hold the
public names of the wbid package."""

import html
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

import wbid

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.mark.skipif(shutil.which("mkdocs", path=str(pathlib.Path(sys.executable).parent)) is None,
                    reason="needs mkdocs (pip install '.[docs]')")
def test_docs_build_without_warnings_and_document_the_api(tmp_path):
    mkdocs = pathlib.Path(sys.executable).parent / "mkdocs"
    run = subprocess.run([str(mkdocs), "build", "--strict", "-d", str(tmp_path / "site")], cwd=ROOT,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "WARNING" not in run.stderr, run.stderr
    text = ""
    for page in (tmp_path / "site" / "api").glob("*/index.html"):
        text += html.unescape(re.sub(r"<[^>]+>", " ", page.read_text()))
    public = [n for n in dir(wbid) if not n.startswith("_") and (n[0].isupper() or callable(getattr(wbid, n)))
              and not isinstance(getattr(wbid, n), type(wbid))]
    missing = [n for n in public if f"wbid.{n}" not in text]
    # the methods of the compiled classes, each with its name in the reference
    missing += [f"{n}.{attr}" for n in public if isinstance(getattr(wbid, n), type)
                for attr, value in vars(getattr(wbid, n)).items()
                if not attr.startswith("_") and type(value).__name__ == "nb_method" and attr not in text]
    assert not missing, f"not in the API reference: {missing}"
