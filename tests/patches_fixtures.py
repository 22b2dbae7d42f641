"""Known-truth frame stacks and velocity rasters for the patch tests.

A blurred-noise texture translates east by an integer number of stack pixels
per frame, so every frame is an exact copy of the texture and the true surface
velocity is known exactly: SHIFT_PX * RES * FPS m/s east.
"""

import numpy as np

from riverflow.engine.geotiff import FrameStackWriter, Grid, write_velocity_raster

RES = 0.01          # m/px of the stack
FPS = 25.0
SHIFT_PX = 2        # stack px per frame, east
SPEED = SHIFT_PX * RES * FPS   # 0.5 m/s
X0, Y0 = 500000.0, 6100000.0
WIDTH, HEIGHT = 400, 300
CRS_EPSG = 32634


def crs_wkt(epsg=CRS_EPSG):
    from osgeo import osr

    srs = osr.SpatialReference()
    srs.ImportFromEPSG(epsg)
    return srs.ExportToWkt()


def stack_grid(width=WIDTH, height=HEIGHT, x0=X0, y0=Y0):
    return Grid(x0, y0, RES, width, height, crs_wkt())


def texture(height, width, seed=3):
    import cv2

    rng = np.random.default_rng(seed)
    noise = rng.random((height, width)).astype(np.float32)
    blurred = cv2.GaussianBlur(noise, (0, 0), 1.5)
    blurred = (blurred - blurred.min()) / (blurred.max() - blurred.min())
    # 20..235: no pixel is 0 (0 means "outside the footprint" in a frame stack)
    return (20 + 215 * blurred).astype(np.uint8)


def write_translating_stack(path, frames=10, grid=None, rgb=False, blank_west_px=0):
    """Texture moving east SHIFT_PX px per frame; ``blank_west_px`` columns set to 0 (no data)."""
    grid = grid or stack_grid()
    tex = texture(grid.height, grid.width + SHIFT_PX * frames + 8)
    off = SHIFT_PX * frames + 4
    with FrameStackWriter(path, grid, frames, FPS, channels=3 if rgb else 1, source="synthetic") as w:
        for k in range(frames):
            start = off - SHIFT_PX * k
            frame = tex[:, start:start + grid.width].copy()
            if blank_west_px:
                frame[:, :blank_west_px] = 0
            if rgb:
                frame = np.dstack([frame, frame // 2 + 10, 255 - frame])
            w.write(frame)
    return path


def write_uniform_velocity(path, u=SPEED, v=0.0, grid=None, mask=None):
    grid = grid or stack_grid()
    uu = np.full(grid.shape, u)
    vv = np.full(grid.shape, v)
    return write_velocity_raster(path, grid, uu, vv, mask=mask)


def box_wkt(xmin, ymin, xmax, ymax):
    return f"POLYGON(({xmin} {ymin},{xmax} {ymin},{xmax} {ymax},{xmin} {ymax},{xmin} {ymin}))"


def grid_box_wkt(c0, r0, c1, r1, grid=None):
    """Polygon covering stack columns c0..c1 and rows r0..r1 (pixel edges)."""
    grid = grid or stack_grid()
    xa, ya = grid.pixel_to_map(c0, r1)
    xb, yb = grid.pixel_to_map(c1, r0)
    return box_wkt(float(xa), float(ya), float(xb), float(yb))


def write_rotating_stack(stack_path, ref_path, frames=6, deg_per_frame=0.6, grid=None):
    """Texture in rigid-body rotation (counter-clockwise on the map) about the stack centre.

    Each frame is the texture rotated once (cv2.warpAffine), so the exact surface
    velocity is u = -w (Y - Yc), v = w (X - Xc) with w = deg_per_frame * FPS in
    rad/s: a field that varies across a patch, unlike the uniform one.
    Returns the rotation centre (Xc, Yc) in map coordinates.
    """
    import cv2

    grid = grid or stack_grid()
    big = texture(grid.height + 200, grid.width + 200, seed=5)
    cx, cy = (grid.width - 1) / 2.0, (grid.height - 1) / 2.0   # cv2 pixel-centre coordinates
    with FrameStackWriter(stack_path, grid, frames, FPS, source="synthetic rotation") as w:
        for k in range(frames):
            m = cv2.getRotationMatrix2D((cx + 100, cy + 100), deg_per_frame * k, 1.0)
            rotated = cv2.warpAffine(big, m, (big.shape[1], big.shape[0]), flags=cv2.INTER_CUBIC)
            w.write(np.clip(rotated[100:100 + grid.height, 100:100 + grid.width], 1, 255))
    xc, yc = grid.pixel_to_map(cx + 0.5, cy + 0.5)
    omega = np.radians(deg_per_frame) * FPS
    X, Y = grid.cell_centres()
    write_velocity_raster(ref_path, grid, -omega * (Y - yc), omega * (X - xc))
    return float(xc), float(yc)
