"""The environment's pictures (render_mode "rgb_array" and "human"), drawn
as covanim draws its frames (covtools.panel): the field of interest, each
drone's camera footprint tinted by its colour, overlap red, the drones as
numbered discs (side by side when they share a ground cell), the step,
coverage, overlap and altitudes under the panel. The footprints are the C
core's (covpy_drone_footprint), not recomputed here.

"human" shows the same picture in a pygame window, at most
metadata["render_fps"] frames per second; without a display it raises a
RuntimeError that says so (SDL_VIDEODRIVER=dummy draws into no window, as
in the tests).
"""

import os

import numpy as np

DPI = 100
HEADLESS = ("offscreen", "dummy")


class Renderer:
    def __init__(self, env):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        from covtools import panel
        self.env = env
        self.panel_mod = panel
        W, H = env.render_size
        self.size = (W, H)
        self.fig = Figure(figsize=(W / DPI, H / DPI), dpi=DPI)
        FigureCanvasAgg(self.fig)
        handles = [Patch(fc=panel.FOI_COLOR, label="field of interest"),
                   Patch(fc=panel.OVERLAP_COLOR, label="overlap")]
        handles += [Line2D([], [], marker="o", ls="", mfc=panel.color(i), mec="black",
                           label=f"drone {i}") for i in range(env.n)]
        self.fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 4),
                        fontsize=7.5, frameon=False, bbox_to_anchor=(0.5, 0.0))
        self.title = self.fig.suptitle("", fontsize=9.5, y=1 - 6 / H, va="top")
        self.ax = None
        self.panel = None
        self.phase = None
        self.window = None
        self.clock = None

    def _layout(self):
        """The panel of the field in force (made again when the phase's
        field changes)."""
        env = self.env
        if self.ax is not None:
            self.ax.remove()
        W, H = self.size
        foi = env.field().astype(bool)
        nx, ny = foi.shape
        rows = -(-(env.n + 2) // 4)
        top, bottom = 44, 30 + 14 * rows
        cell = min((W - 40) / ny, (H - top - bottom) / nx)
        w, h = cell * ny, cell * nx
        self.ax = self.fig.add_axes(((W - w) / 2 / W, (bottom + (H - top - bottom - h)) / H,
                                     w / W, h / H))
        self.panel = self.panel_mod.FieldPanel(self.ax, foi, env.n)
        self.phase = env.phase

    def frame(self):
        """The picture of the environment's state, uint8 (H, W, 3)."""
        env = self.env
        if self.panel is None or self.phase != env.phase:
            self._layout()
        w = env.world
        drones = [tuple(int(v) for v in p) for p in env.positions]
        fps = [w.drone_footprint(env.phase, env.positions, i).astype(bool) for i in range(env.n)]
        cov, ovl, ok = w.look(env.phase, env.positions)
        end = ", success" if ok else (", truncated" if env.t >= env.max_steps else "")
        self.panel.show(drones, fps, f"step {env.t}: coverage {cov}/"
                                     f"{w.info.foi_cells[env.phase]}, overlap {ovl}{end}, z "
                        + ",".join(str(z) for _, _, z in drones))
        self.title.set_text(f"{w.name}, episode {env.episode} (phase {env.phase}: "
                            f"{w.field_name(env.phase)}, {w.fov_deg(env.phase):g} deg)")
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def show(self):
        """Draws the picture into the window, paced to render_fps."""
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame
        if self.window is None:
            why = None
            try:
                pygame.display.init()
                # SDL falls back to a window nobody sees when there is no
                # display: only when asked for (SDL_VIDEODRIVER) is that fine
                driver = pygame.display.get_driver()
                if driver in HEADLESS and os.environ.get("SDL_VIDEODRIVER") != driver:
                    why = f"SDL found no display and chose its {driver} driver"
                else:
                    self.window = pygame.display.set_mode(self.size)
            except pygame.error as e:
                why = str(e)
            if why is not None:
                pygame.display.quit()
                raise RuntimeError(f"render_mode 'human' needs a display ({why}): run it where "
                                   "DISPLAY or WAYLAND_DISPLAY is set (e.g. under xvfb-run), "
                                   "or use render_mode 'rgb_array' (SDL_VIDEODRIVER=dummy "
                                   "draws into no window)")
            pygame.display.set_caption(f"covswarm: {self.env.world.name}")
            self.clock = pygame.time.Clock()
        img = self.frame()
        surf = pygame.surfarray.make_surface(np.ascontiguousarray(img.swapaxes(0, 1)))
        self.window.blit(surf, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        self.clock.tick(self.env.metadata["render_fps"])

    def window_pixels(self):
        """What the window shows, uint8 (H, W, 3) (for tests)."""
        import pygame
        return np.asarray(pygame.surfarray.array3d(self.window)).swapaxes(0, 1)

    def close(self):
        if self.window is not None:
            import pygame
            pygame.display.quit()
            self.window = None
