import sys

from nfgen.cli import entry

sys.exit(entry())
