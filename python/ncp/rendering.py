"""Frames of ncp's scenes as ``(height, width, 3)`` uint8 images, drawn with numpy alone.

The environments know nothing of drawing (as in C++, where src/report/animation.cpp draws
episodes from their traces): a scene is drawn from the current observation, the scene's fixed
points (``landmarks``) and, for the scenes that need more than one observation, the path so far
(the rover) or the distance run (the cheetah, whose x is not observed).
"""

import math

import numpy as np

BLUE, RED, GREEN = (31, 119, 180), (214, 39, 40), (44, 160, 44)
BLACK, GREY, LIGHT = (0, 0, 0), (127, 127, 127), (225, 225, 225)
WHITE, GROUND = (255, 255, 255), (205, 190, 160)

# Environment steps per second of each scene (src/report/animation.cpp's step_seconds); the
# Gym mountain car has no time unit: Gymnasium renders it at 30 frames per second.
FRAMES_PER_SECOND = {
    "roboschool_pendulum": 60, "mujoco_pendulum": 25, "rllab_cart_pole": 20,
    "gym_mountain_car": 30, "rllab_mountain_car": 20, "rover": 10, "half_cheetah": 20,
    "none": 30,
}


class Canvas:
    """An image over a rectangle of the world (y up), with equal scales along x and y."""

    def __init__(self, width, height, x_range, y_low, background=WHITE):
        self.image = np.empty((height, width, 3), np.uint8)
        self.image[:] = background
        x0, x1 = x_range
        self.scale = width / (x1 - x0)  # pixels per world unit, along both axes
        self.x0, self.y1 = x0, y_low + height / self.scale
        self.xs = x0 + (np.arange(width) + 0.5) / self.scale  # pixel centres
        self.ys = self.y1 - (np.arange(height) + 0.5) / self.scale  # row 0 at the top

    def _window(self, x_min, x_max, y_min, y_max):
        height, width = self.image.shape[:2]
        c0 = max(0, math.floor((x_min - self.x0) * self.scale))
        c1 = min(width, math.ceil((x_max - self.x0) * self.scale) + 1)
        r0 = max(0, math.floor((self.y1 - y_max) * self.scale))
        r1 = min(height, math.ceil((self.y1 - y_min) * self.scale) + 1)
        return r0, r1, c0, c1

    def capsule(self, start, end, radius, colour):
        """A line of width 2 * radius with round ends (a disc when start == end)."""
        radius = max(radius, 0.6 / self.scale)  # at least about a pixel wide
        (px, py), (qx, qy) = start, end
        r0, r1, c0, c1 = self._window(min(px, qx) - radius, max(px, qx) + radius,
                                      min(py, qy) - radius, max(py, qy) + radius)
        if r0 >= r1 or c0 >= c1:
            return
        x, y = self.xs[None, c0:c1], self.ys[r0:r1, None]
        dx, dy = qx - px, qy - py
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else np.clip(((x - px) * dx + (y - py) * dy) / length2, 0, 1)
        inside = (x - px - t * dx) ** 2 + (y - py - t * dy) ** 2 <= radius * radius
        self.image[r0:r1, c0:c1][inside] = colour

    def disc(self, centre, radius, colour):
        self.capsule(centre, centre, radius, colour)

    def polyline(self, points, radius, colour):
        for a, b in zip(points[:-1], points[1:]):
            self.capsule(a, b, radius, colour)

    def rectangle(self, x_min, y_min, x_max, y_max, colour):
        r0, r1, c0, c1 = self._window(x_min, x_max, y_min, y_max)
        inside = ((self.xs[None, c0:c1] >= x_min) & (self.xs[None, c0:c1] <= x_max)
                  & (self.ys[r0:r1, None] >= y_min) & (self.ys[r0:r1, None] <= y_max))
        self.image[r0:r1, c0:c1][inside] = colour

    def fill_below(self, curve, colour):
        """Every pixel under y = curve(x)."""
        self.image[self.ys[:, None] <= curve(self.xs)[None, :]] = colour


def _cart_pole(canvas, x, theta, theta_sign, pole, half_width, rail):
    canvas.capsule((-rail - 0.5, 0), (rail + 0.5, 0), 0.008, GREY)
    for end in (-rail, rail):
        canvas.capsule((end, -0.12 * pole), (end, 0.12 * pole), 0.012, GREY)
    canvas.rectangle(x - half_width, -half_width / 2, x + half_width, half_width / 2, BLUE)
    tip = (x + theta_sign * pole * math.sin(theta), pole * math.cos(theta))
    canvas.capsule((x, 0), tip, 0.035 * pole, RED)
    canvas.disc((x, 0), half_width / 6, BLACK)


def _mountain_car(canvas, x, hill, car_length, goal):
    canvas.fill_below(hill, GROUND)
    xs = np.linspace(canvas.xs[0], canvas.xs[-1], 200)
    canvas.polyline(list(zip(xs, hill(xs))), 0.006 * car_length / 0.1, BLACK)
    base = float(hill(np.array([goal]))[0])
    canvas.capsule((goal, base), (goal, base + 1.2 * car_length), 0.004, BLACK)
    canvas.rectangle(goal, base + 0.85 * car_length, goal + 0.5 * car_length,
                     base + 1.2 * car_length, GREEN)
    # The car along the slope: a body and two wheels on the track.
    step = 1e-4
    slope = (hill(np.array([x + step]))[0] - hill(np.array([x - step]))[0]) / (2 * step)
    along = np.array([1.0, slope]) / math.hypot(1.0, slope)
    normal = np.array([-along[1], along[0]])
    ground = np.array([x, float(hill(np.array([x]))[0])])
    wheel = 0.15 * car_length
    body = ground + normal * (wheel + 0.25 * car_length)
    half = 0.5 * car_length * along
    canvas.capsule(body - half * 0.7, body + half * 0.7, 0.25 * car_length, BLUE)
    for side in (-0.55, 0.55):
        canvas.disc(ground + normal * wheel + side * car_length * along, wheel, BLACK)


def cheetah_segments(x, obs):
    """The cheetah's eight capsules (torso, head, back thigh, shin, foot, front thigh, shin,
    foot) as ((x0, z0), (x1, z1)) from its observation, with the torso at x: a port of
    src/report/cheetah_pose.cpp (models/half-cheetah.xml's bodies and capsules)."""

    # A body's frame is (x, z, angle about +y), as the C++ Frame.
    def apply(f, px, pz):
        fx, fz, a = f
        c, s = math.cos(a), math.sin(a)
        return fx + px * c + pz * s, fz - px * s + pz * c

    def child(f, px, pz, joint):
        cx, cz = apply(f, px, pz)
        return cx, cz, f[2] + joint

    def segment(f, cx, cz, axis_angle, half_length):
        dx, dz = half_length * math.sin(axis_angle), half_length * math.cos(axis_angle)
        return apply(f, cx - dx, cz - dz), apply(f, cx + dx, cz + dz)

    torso = (x, 0.7 + obs[0], obs[1])
    bthigh = child(torso, -0.5, 0, obs[2])
    bshin = child(bthigh, 0.16, -0.25, obs[3])
    bfoot = child(bshin, -0.28, -0.14, obs[4])
    fthigh = child(torso, 0.5, 0, obs[5])
    fshin = child(fthigh, -0.14, -0.24, obs[6])
    ffoot = child(fshin, 0.13, -0.18, obs[7])
    return [segment(torso, 0, 0, math.pi / 2, 0.5), segment(torso, 0.6, 0.1, 0.87, 0.15),
            segment(bthigh, 0.1, -0.13, -3.8, 0.145), segment(bshin, -0.14, -0.07, -2.03, 0.15),
            segment(bfoot, 0.03, -0.097, -0.27, 0.094), segment(fthigh, -0.07, -0.12, 0.52, 0.133),
            segment(fshin, 0.065, -0.09, -0.6, 0.106), segment(ffoot, 0.045, -0.07, -0.6, 0.07)]


def _cheetah(canvas, x, obs):
    canvas.rectangle(canvas.xs[0] - 1, canvas.ys[-1] - 1, canvas.xs[-1] + 1, 0, GROUND)
    for tick in np.arange(math.floor(canvas.xs[0] * 2) / 2, canvas.xs[-1] + 0.5, 0.5):
        canvas.capsule((tick, 0), (tick, -0.05), 0.006, GREY)  # they pass by as it runs
    for i, (start, end) in enumerate(cheetah_segments(x, obs)):
        canvas.capsule(start, end, 0.046, BLUE if i < 2 else RED if i < 5 else GREEN)


def _rover(canvas, obs, landmarks, trail):
    canvas.polyline(landmarks, 0.004, LIGHT)
    for point in landmarks:
        canvas.disc(point, 0.012, GREY)
    if len(trail) > 1:
        canvas.polyline(trail, 0.005, BLUE)
    x, y, heading = obs[0], obs[1], obs[2]
    canvas.capsule((x, y), (x + 0.08 * math.cos(heading), y + 0.08 * math.sin(heading)), 0.007,
                   RED)
    canvas.disc((x, y), 0.02, RED)


def _rover_view(landmarks, width, height):
    points = np.array(list(landmarks) + [(0.0, 0.0)])
    (x_min, y_min), (x_max, y_max) = points.min(axis=0) - 0.15, points.max(axis=0) + 0.15
    # Both extents fit: the wider one (in the image's proportions) sets the scale.
    span = max(x_max - x_min, (y_max - y_min) * width / height)
    centre_x, centre_y = (x_min + x_max) / 2, (y_min + y_max) / 2
    return (centre_x - span / 2, centre_x + span / 2), centre_y - span * height / width / 2


def draw(scene, observation, *, landmarks=(), trail=(), distance=0.0, width=600, height=400):
    """The frame of `scene` (ncp._ncp._Env.scene) at `observation`. `trail`: the rover's
    (x, y) so far; `distance`: the cheetah's x (its observed velocity summed times 0.05 s)."""
    obs = np.asarray(observation, dtype=np.float64)
    if scene in ("roboschool_pendulum", "mujoco_pendulum"):
        canvas = Canvas(width, height, (-1.3, 1.3), -0.55)  # the pole's 0.6 m mid-height
        theta = obs[1] if scene == "mujoco_pendulum" else math.atan2(obs[3], obs[2])
        _cart_pole(canvas, obs[0], theta, 1.0, 0.6, 0.1, 1.0)
    elif scene == "rllab_cart_pole":
        canvas = Canvas(width, height, (-2.6, 2.6), -1.2)
        _cart_pole(canvas, obs[0], obs[2], -1.0, 1.0, 0.29, 2.4)
    elif scene == "gym_mountain_car":
        canvas = Canvas(width, height, (-1.2, 0.6), 0.0)
        _mountain_car(canvas, obs[0], lambda x: np.sin(3 * x) * 0.45 + 0.55, 0.1, 0.45)
    elif scene == "rllab_mountain_car":
        canvas = Canvas(width, height, (-2.0, 2.0), -0.1)
        _mountain_car(canvas, obs[0], lambda x: 1 - np.cos(np.pi * x / 2), 0.2, 0.6)
    elif scene == "rover":
        x_range, y_low = _rover_view(landmarks, width, height)
        canvas = Canvas(width, height, x_range, y_low)
        _rover(canvas, obs, [tuple(p) for p in landmarks], list(trail))
    elif scene == "half_cheetah":
        canvas = Canvas(width, height, (distance - 1.5, distance + 1.5), -0.3)
        _cheetah(canvas, distance, obs)
    else:
        canvas = Canvas(width, height, (0.0, 1.0), 0.0)
    return canvas.image


class HumanWindow:
    """Frames shown in a pygame window at the scene's rate, as Gymnasium's "human" mode."""

    def __init__(self, fps):
        import pygame  # checked by the environment before it chose this mode

        self._pygame, self._fps = pygame, fps
        self._screen = self._clock = None

    def show(self, frame):
        pygame = self._pygame
        if self._screen is None:
            pygame.init()
            pygame.display.init()
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pygame.event.pump()
        self._clock.tick(self._fps)
        pygame.display.flip()

    def close(self):
        if self._screen is not None:
            self._pygame.display.quit()
            self._pygame.quit()
            self._screen = None
