"""mkdocs build hook: serve the benchmark results and the notebooks from where they live.

The pages link to ``../benchmarks/results/*`` and ``../notebooks/*.ipynb``, paths that are
right in the repository (so the Markdown reads correctly on its own); this hook adds those
files to the site under the same paths (``benchmarks/results/*``, ``notebooks/*``) and
rewrites the links to match, so nothing is copied into ``docs/`` and ``mkdocs build --strict``
still checks every link.
"""

import os
import posixpath
import re

from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

# repository folders served at the same path in the site
_MOUNTS = ("benchmarks/results", "notebooks")
_SUFFIXES = (".md", ".png", ".ipynb")
_LINK = re.compile(r"(\]\()([^)\s#]+)")


def _root(config):
    return os.path.dirname(os.path.abspath(config["config_file_path"]))


@event_priority(100)  # before mkdocs-jupyter turns the notebooks into pages
def on_files(files, config):
    root = _root(config)
    for src in _MOUNTS:
        for name in sorted(os.listdir(os.path.join(root, src))):
            if name.endswith(_SUFFIXES):
                files.append(File(f"{src}/{name}", src_dir=root, dest_dir=config["site_dir"],
                                  use_directory_urls=config["use_directory_urls"]))
    return files


def on_page_markdown(markdown, page, config, files):
    root = _root(config)
    page_dir = posixpath.dirname(page.file.src_uri)
    here = os.path.dirname(page.file.abs_src_path)

    def rewrite(match):
        target = match.group(2)
        if "://" in target:
            return match.group(0)
        repo_path = os.path.relpath(os.path.normpath(os.path.join(here, target)), root)
        site_path = repo_path.replace(os.sep, "/")
        if site_path.startswith(tuple(src + "/" for src in _MOUNTS)):
            return match.group(1) + posixpath.relpath(site_path, page_dir or ".")
        return match.group(0)

    return _LINK.sub(rewrite, markdown)
