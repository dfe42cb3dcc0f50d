"""The case of Simiu & Carasso (1985), run with both tether models and written to NetCDF.

    python studies/paper_1985.py -o paper_out [--duration 270] [--set tether.tension=2e7 ...]

The same as ``tlp-ti paper``: it calls the same code.
"""

import sys

from tlp_ti.cli import main

if __name__ == "__main__":
    sys.exit(main(["paper", *sys.argv[1:]]))
