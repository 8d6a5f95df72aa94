"""Progress of `./arm demo`: one line per step, and a bar redrawn in place on long steps when
stderr is a terminal (an own small bar: no extra dependency)."""
import sys
import time

WIDTH = 28
SPINNER = "|/-\\"


class Progress:
    def __init__(self, live):
        self.live = live
        self.what, self.total, self.shown, self.drawn = "", None, 0.0, False

    def line(self, text):
        self.finish()
        print(text, flush=True)

    def start(self, what, total):
        """`total` s of simulated time, or None when unknown (a spinner then)."""
        self.what, self.total, self.shown = what, total, 0.0

    def update(self, done):
        now = time.monotonic()
        if not self.live or now - self.shown < 0.1:
            return
        self.shown = now
        if self.total:
            k = int(WIDTH * min(1.0, max(0.0, done / self.total)))
            bar = f"[{'#' * k}{'.' * (WIDTH - k)}] {done:6.2f}/{self.total:.2f} s"
        else:
            bar = f"[{SPINNER[int(now * 8) % 4]}] {done:6.2f} s"
        sys.stderr.write(f"\r      {bar} {self.what}"[:110])
        sys.stderr.flush()
        self.drawn = True

    def finish(self):
        if self.drawn:
            sys.stderr.write("\r" + " " * 110 + "\r")
            sys.stderr.flush()
            self.drawn = False
