"""One field panel as covanim draws it, for covanim's frames and for the
environment's rendering (covswarm, render_mode "rgb_array" and "human").

The ground is drawn as the field CSV reads (row = x down, column = y
across): cells of interest green, each drone's camera footprint tinted by
the drone's colour, cells seen by two or more cameras red, cells of interest
nobody sees pale. Each drone is a numbered disc on its ground cell; drones
that share a ground cell (at different altitudes) are drawn side by side
within it, lowest first, never one on top of the other.
"""

import numpy as np

COLORS = ["#1565c0", "#ef6c00", "#6a1b9a", "#00897b", "#c2185b"]
FOI_COLOR = "#9fd89a"
OVERLAP_COLOR = "#e53935"
UNSEEN_TINT = "#e8f5e9"
GRID_COLOR = "#bbbbbb"
MARKER_PT = 11.0     # a drone's disc alone on its cell, in points (at most)


def color(i):
    return COLORS[i % len(COLORS)]


def frame_image(foi, footprints):
    """RGB [nx, ny, 3] of the field: FOI green, unseen FOI pale, each
    footprint (a bool [nx, ny] per drone, in drone order) tinted by its
    drone, overlap red."""
    import matplotlib.colors as mc
    foi = np.asarray(foi, dtype=bool)
    nx, ny = foi.shape
    img = np.ones((nx, ny, 3))
    img[foi] = mc.to_rgb(FOI_COLOR)
    count = np.zeros((nx, ny), dtype=int)
    for i, fp in enumerate(footprints):
        fp = np.asarray(fp, dtype=bool)
        count += fp
        c = np.array(mc.to_rgb(color(i)))
        img[fp] = 0.6 * img[fp] + 0.4 * c
    img[count >= 2] = mc.to_rgb(OVERLAP_COLOR)
    unseen = foi & (count == 0)
    img[unseen] = 0.5 * img[unseen] + 0.5 * np.array(mc.to_rgb(UNSEEN_TINT))
    return img


def marker_layout(drones):
    """[(column, row, share)] per drone: the centre of its disc in the
    panel's data coordinates (cell (x, y) spans columns y .. y+1 and rows
    x .. x+1) and how many drones share its ground cell. k drones on one
    cell sit side by side across it, ordered by altitude (then number)."""
    cells = {}
    for i, (x, y, z) in enumerate(drones):
        cells.setdefault((int(x), int(y)), []).append((int(z), i))
    out = [None] * len(drones)
    for (x, y), members in cells.items():
        k = len(members)
        for j, (_, i) in enumerate(sorted(members)):
            out[i] = (y + (j + 0.5) / k, x + 0.5, k)
    return out


class FieldPanel:
    """The artists of one panel on a matplotlib axes: the field image, the
    grid, a disc and a number per drone, a status line under it."""

    def __init__(self, ax, foi, n_drones, status_size=8.5):
        self.ax = ax
        self.foi = np.asarray(foi, dtype=bool)
        nx, ny = self.foi.shape
        self.im = ax.imshow(frame_image(self.foi, []), interpolation="nearest",
                            extent=(0, ny, nx, 0))
        ax.set_xticks(np.arange(ny + 1), minor=True)
        ax.set_yticks(np.arange(nx + 1), minor=True)
        ax.grid(which="minor", color=GRID_COLOR, lw=0.6)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.tick_params(which="both", length=0)
        self.dots = [ax.plot([], [], marker="o", ms=MARKER_PT, mfc=color(i), mec="black",
                             mew=1.0, ls="")[0] for i in range(n_drones)]
        self.labels = [ax.text(0, 0, "", ha="center", va="center", fontsize=7, color="white",
                               fontweight="bold") for _ in range(n_drones)]
        self.status = ax.text(0.5, -0.03, "", transform=ax.transAxes, ha="center", va="top",
                              fontsize=status_size)

    def cell_points(self):
        """The width of one cell in points, as the axes is laid out now."""
        fig = self.ax.figure
        ny = self.foi.shape[1]
        return self.ax.get_position().width * fig.get_figwidth() * 72.0 / ny

    def show(self, drones, footprints, status):
        """Draws a state: drones [(x, y, z)], their footprints (bool [nx, ny]
        each), the status text. Returns the artists changed."""
        self.im.set_data(frame_image(self.foi, footprints))
        cell = self.cell_points()
        for i, (col, row, k) in enumerate(marker_layout(drones)):
            # a disc fits its share of the cell's width
            ms = min(MARKER_PT, 0.8 * cell / k)
            self.dots[i].set_data([col], [row])
            self.dots[i].set_markersize(ms)
            self.labels[i].set_position((col, row))
            self.labels[i].set_text(f"{i}")
            self.labels[i].set_fontsize(min(7.0, 0.6 * ms))
        self.status.set_text(status)
        return [self.im, self.status, *self.dots, *self.labels]
