"""Progress on stderr while a command works: the optimizer's iterations, the mission's
simulated time and the reproduction's tasks. The first two show only on a terminal;
the tasks show as a bar there, else as a line per tenth."""

from __future__ import annotations

import sys

__all__ = ["SweepProgress", "mission_progress", "progress_printer"]


def progress_printer(iterations: int):
    """A one-line progress display on stderr, only when stderr is a terminal."""
    if not sys.stderr.isatty():
        return None

    def show(iteration: int, best: float) -> None:
        end = "\n" if iteration >= iterations else ""
        print(
            f"\r  iteration {iteration:4d}/{iterations}  best {best:.6g}",
            end=end,
            file=sys.stderr,
            flush=True,
        )

    return show


def mission_progress():
    """A one-line progress bar of simulated time on stderr, only when it is a terminal."""
    if not sys.stderr.isatty():
        return None
    width = 30

    def show(t: float, t_max: float, arrived: int, fleet: int) -> None:
        done = min(1.0, t / t_max) if t_max > 0 else 1.0
        bar = "#" * round(done * width)
        print(
            f"\r  mission [{bar:<{width}}] t {t:6.1f} s  arrived {arrived}/{fleet}",
            end="\n" if arrived == fleet else "",
            file=sys.stderr,
            flush=True,
        )

    return show


class SweepProgress:
    """Tasks done, failed and remaining: a bar on a terminal, else a line per 10 %."""

    def __init__(self) -> None:
        self.tty = sys.stderr.isatty()
        self.last = -1
        self.shown = False

    def __call__(self, done: int, failed: int, remaining: int) -> None:
        total = done + failed + remaining
        if total == 0:
            return
        frac = (done + failed) / total
        text = f"{done} done, {failed} failed, {remaining} remaining"
        if self.tty:
            width = 30
            fill = round(frac * width)
            print(f"\r[{'#' * fill}{'.' * (width - fill)}] {text}   ", end="", file=sys.stderr)
            self.shown = True
        else:
            decile = int(frac * 10)
            if decile != self.last:
                self.last = decile
                print(f"tasks: {text}", file=sys.stderr)
        sys.stderr.flush()

    def close(self) -> None:
        if self.tty and self.shown:
            print(file=sys.stderr)
            self.shown = False
