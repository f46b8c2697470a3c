"""``python -m drake_contact.cli``: the ``drake-contact`` command."""

import sys

from drake_contact.cli import main

if __name__ == "__main__":  # imported, as the API reference's listing does, it runs nothing
    sys.exit(main())
