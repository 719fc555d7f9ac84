"""`python -m wbid --cmake-prefix-path`: where C++ users find wbid's CMake package."""

import pathlib
import sys

from .loading import robots_dir


def cmake_prefix_path() -> str:
    """`<site-packages>/wbid` (wbid's CMake config) and `cmeel.prefix` (its dependencies)."""
    here = pathlib.Path(__file__).resolve().parent
    return ";".join([str(here), str(robots_dir().parents[2])])


if __name__ == "__main__":
    if "--cmake-prefix-path" in sys.argv:
        print(cmake_prefix_path())
    else:
        from .cli import main

        sys.exit(main())
