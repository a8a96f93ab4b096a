"""Type hints of the extension module `penumbra._penumbra` (see `penumbra` for the documented API)."""

from collections.abc import Sequence
from os import PathLike
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

__version__: str
PASS_SAMPLES: int
DEFAULT_MAX_MEMORY: int
ADAPTIVE_DECISION_PASSES: int

class SceneError(ValueError):
    """A scene file or builder call that cannot be read or built."""

class NativeScene:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def spp(self) -> int: ...
    @property
    def gamma(self) -> float: ...
    @property
    def output(self) -> str: ...
    def info(self) -> dict[str, Any]: ...

class NativeBuilder:
    def __init__(self) -> None: ...
    def size(self, width: int, height: int) -> None: ...
    def camera(self, eye: Sequence[float], at: Sequence[float], up: Sequence[float], fovy: float) -> None: ...
    def orthographic_camera(
        self, eye: Sequence[float], at: Sequence[float], up: Sequence[float], height: float
    ) -> None: ...
    def material(
        self,
        ambient: Sequence[float],
        diffuse: Sequence[float],
        specular: Sequence[float],
        shininess: float,
        emission: Sequence[float],
        brdf: str,
        roughness: float,
        ior: float,
        transmission: Sequence[float],
        metallic: float,
        opacity: float,
        maps: Sequence[tuple[str, int, str]],
        alpha_mode: str,
        alpha_cutoff: float,
        bump_scale: float,
    ) -> int: ...
    def image_texture(
        self,
        path: str | PathLike[str],
        color_space: str,
        wrap: str,
        scale: Sequence[float],
        offset: Sequence[float],
    ) -> int: ...
    def checkerboard(self, even: Sequence[float], odd: Sequence[float], checks: Sequence[float]) -> int: ...
    def environment_map(self, path: str | PathLike[str], scale: float, rotation: float) -> None: ...
    def environment_color(self, color: Sequence[float]) -> None: ...
    def environment_visible(self, visible: bool) -> None: ...
    def triangle(
        self,
        p: Sequence[Sequence[float]],
        material: int,
        normals: Sequence[Sequence[float]] | None = None,
        uvs: Sequence[Sequence[float]] | None = None,
    ) -> None: ...
    def sphere(
        self, center: Sequence[float], radius: float, material: int, transform: npt.ArrayLike | None = None
    ) -> None: ...
    def partial_sphere(
        self,
        center: Sequence[float],
        radius: float,
        ymin: float,
        ymax: float,
        phimax: float,
        material: int,
        transform: npt.ArrayLike | None = None,
    ) -> None: ...
    def round_solid(
        self,
        kind: str,
        base: Sequence[float],
        radius: float,
        height: float,
        open: bool,
        material: int,
        transform: npt.ArrayLike | None = None,
    ) -> None: ...
    def cuboid(
        self, min: Sequence[float], max: Sequence[float], material: int, transform: npt.ArrayLike | None = None
    ) -> None: ...
    def disk(
        self,
        center: Sequence[float],
        normal: Sequence[float],
        radius: float,
        material: int,
        transform: npt.ArrayLike | None = None,
    ) -> None: ...
    def polygon(
        self, vertices: Sequence[Sequence[float]], material: int, transform: npt.ArrayLike | None = None
    ) -> None: ...
    def add_mesh(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: npt.ArrayLike | None = None,
        name: str = "mesh",
        uvs: npt.ArrayLike | None = None,
        uv_indices: npt.ArrayLike | None = None,
    ) -> int: ...
    def instance(self, mesh: int, material: int, transform: npt.ArrayLike | None = None) -> None: ...
    def point_light(self, position: Sequence[float], color: Sequence[float], attenuation: Sequence[float]) -> None: ...
    def spot_light(
        self,
        position: Sequence[float],
        direction: Sequence[float],
        color: Sequence[float],
        inner_degrees: float,
        outer_degrees: float,
    ) -> None: ...
    def directional_light(self, direction: Sequence[float], color: Sequence[float]) -> None: ...
    def quad_light(
        self, corner: Sequence[float], edge_ab: Sequence[float], edge_ac: Sequence[float], radiance: Sequence[float]
    ) -> None: ...
    def setting(self, name: str, value: Any) -> None: ...
    def advisories(self) -> list[str]: ...
    def build(self) -> NativeScene: ...

def load_file(
    path: str | PathLike[str],
    strict: bool = False,
    size: tuple[int, int] | None = None,
    integrator: str | None = None,
    maxdepth: int | None = None,
    envmap: str | PathLike[str] | None = None,
    camera: int | str | None = None,
    gltf_scene: int | None = None,
) -> tuple[NativeScene, str, list[str]]: ...
def load_text(
    name: str,
    text: str,
    strict: bool = False,
    size: tuple[int, int] | None = None,
    integrator: str | None = None,
    maxdepth: int | None = None,
    envmap: str | PathLike[str] | None = None,
) -> tuple[NativeScene, list[str]]: ...
def render(
    scene: NativeScene,
    spp: int | None = None,
    seed: int = 0,
    threads: int | None = None,
    progress: bool = True,
    max_memory: int | None = ...,
    aovs: list[str] | None = None,
    noise_target: float | None = None,
    min_spp: int | None = None,
    max_spp: int | None = None,
    device: str = "cpu",
) -> Any: ...
def check_image_memory(
    scene: NativeScene, max_memory: int | None = ..., aovs: list[str] | None = None, adaptive: bool = False
) -> None: ...
def adaptive_settings(
    scene: NativeScene, spp: int | None, noise_target: float | None, min_spp: int | None, max_spp: int | None
) -> tuple[int, float | None, int | None]: ...
def aov_list(names: list[str], denoise: bool) -> list[str]: ...
def parse_size(text: str) -> int | None: ...
def passes(spp: int) -> list[tuple[int, int]]: ...
def render_tile_sums(
    scene: NativeScene,
    *,
    x0: int,
    y0: int,
    x1: int,
    y1: int,
    sample_start: int,
    sample_end: int,
    spp: int,
    seed: int = 0,
    threads: int | None = None,
    aovs: list[str] | None = None,
    active: npt.NDArray[np.bool_] | None = None,
) -> tuple[Any, ...]: ...
def save_png(image: npt.ArrayLike, path: str | PathLike[str], gamma: float = 1.0) -> None: ...
def save_exr(image: npt.ArrayLike, path: str | PathLike[str]) -> None: ...
def save_aovs(
    images: dict[str, Any], path: str | PathLike[str], format: Literal["exr", "png"], gamma: float
) -> None: ...
def load_denoiser(pyoidn_package: str | None) -> None: ...
def denoise_render(images: dict[str, Any], pyoidn_package: str | None) -> dict[str, Any]: ...
def denoise(
    color: npt.ArrayLike,
    albedo: npt.ArrayLike | None,
    normal: npt.ArrayLike | None,
    pyoidn_package: str | None,
    quality: str,
    prefilter: bool,
) -> npt.NDArray[np.float32]: ...

class Accumulator:
    """Per-pixel float64 sums of whole passes, added as the local renderer adds them."""

    def __init__(
        self,
        width: int,
        height: int,
        aovs: list[str] | None = None,
        noise_target: float | None = None,
        min_spp: int | None = None,
    ) -> None: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    samples: int
    @property
    def active(self) -> npt.NDArray[np.bool_] | None:
        """Adaptive sampling: the pixels still taking samples, bool (height, width)."""
    def end_pass(self, sample_start: int, sample_end: int) -> None:
        """Ends the canonical pass [sample_start, sample_end), all its tiles added."""
    def decide(self) -> bool:
        """Takes adaptive sampling's decision where one is due; whether it did."""
    def add(
        self,
        x0: int,
        y0: int,
        sums: npt.NDArray[np.float64],
        aov_values: npt.NDArray[np.float64] | None = None,
        ids: npt.NDArray[np.uint32] | None = None,
        pass_start: int | None = None,
    ) -> None:
        """Adds one pass's sums of a tile, float64 (rows, columns, 3), top-left at (x0, y0),
        with its AOV sums in an accumulator of AOVs (ids for the pass of sample 0);
        ``pass_start`` (the pass's first sample) is needed with adaptive sampling."""
    def aovs(self) -> dict[str, Any]:
        """The beauty and the AOVs so far, as render(aovs=...) returns them."""
    def image(self) -> npt.NDArray[np.float32]:
        """The mean so far: float32 (height, width, 3)."""
    def sums(self) -> npt.NDArray[np.float64]: ...

class Hits:
    """Nearest hits of N rays."""

    t: npt.NDArray[np.float32]
    """(N,) distance in units of the direction; inf on a miss."""
    prim: npt.NDArray[np.int32]
    """(N,) triangle index; -1 on a miss."""
    uv: npt.NDArray[np.float32]
    """(N, 2) barycentrics of the second and third vertex."""
    normal: npt.NDArray[np.float32]
    """(N, 3) unit geometric normal (v1 - v0) x (v2 - v0); zero on a miss."""
    def __len__(self) -> int: ...

class TriangleMesh:
    """A triangle mesh with its BVH, for batch ray queries."""

    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike) -> None:
        """vertices: float32/float64 (V, 3); faces: integer (F, 3)."""
    @property
    def vertex_count(self) -> int: ...
    @property
    def vertices(self) -> npt.NDArray[np.float32]: ...
    @property
    def faces(self) -> npt.NDArray[np.int64]: ...
    @property
    def bounds(self) -> tuple[list[float], list[float]]: ...
    def __len__(self) -> int: ...
    def intersect(
        self,
        origins: npt.ArrayLike,
        directions: npt.ArrayLike,
        tmin: float | npt.ArrayLike | None = 0.0,
        tmax: float | npt.ArrayLike | None = None,
        *,
        traversal: Literal["auto", "single", "interleaved", "packets", "exact"] = "auto",
    ) -> Hits:
        """Nearest hits of N rays (origins, directions (N, 3)); tmin defaults to 0, tmax to inf.

        traversal: how rays walk the BVH (the same hits, up to near ties in packets)."""
    def occluded(
        self,
        origins: npt.ArrayLike,
        directions: npt.ArrayLike,
        tmin: float | npt.ArrayLike | None = 0.0,
        tmax: float | npt.ArrayLike | None = None,
        *,
        traversal: Literal["auto", "single", "interleaved", "packets", "exact"] = "auto",
    ) -> npt.NDArray[np.bool_]:
        """Whether anything blocks each ray within (tmin, tmax): bool (N,)."""

class NativeViewer:
    @property
    def url(self) -> str: ...
    @property
    def watching(self) -> bool: ...
    @property
    def serving(self) -> bool: ...
    def close(self) -> None: ...

def view_file(
    path: str | PathLike[str],
    text: str,
    strict: bool = False,
    size: tuple[int, int] | None = None,
    integrator: str | None = None,
    maxdepth: int | None = None,
    envmap: str | PathLike[str] | None = None,
    host: str = "127.0.0.1",
    port: int = 0,
    threads: int | None = None,
    spp: int | None = None,
    output: str | PathLike[str] | None = None,
    device: str = "cpu",
) -> NativeViewer: ...
def view_text(
    name: str,
    text: str,
    strict: bool = False,
    size: tuple[int, int] | None = None,
    integrator: str | None = None,
    maxdepth: int | None = None,
    envmap: str | PathLike[str] | None = None,
    host: str = "127.0.0.1",
    port: int = 0,
    threads: int | None = None,
    spp: int | None = None,
    output: str | PathLike[str] | None = None,
    device: str = "cpu",
) -> NativeViewer: ...
def view_builder(
    builder: NativeBuilder,
    host: str = "127.0.0.1",
    port: int = 0,
    threads: int | None = None,
    spp: int | None = None,
    output: str | PathLike[str] | None = None,
    device: str = "cpu",
) -> NativeViewer: ...
