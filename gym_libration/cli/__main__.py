import sys

from gym_libration.cli import main

sys.exit(main())
