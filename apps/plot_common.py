"""What the apps/plot_*.py scripts share (imported from their own folder: `python3 apps/plot_x.py`)."""
import sys


def pyplot(prog):
    """matplotlib.pyplot on the headless Agg backend, or None after saying on stderr that
    matplotlib is missing (the caller exits non-zero)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print(f"{prog}: matplotlib is not installed (pip install matplotlib)", file=sys.stderr)
        return None
    return plt
