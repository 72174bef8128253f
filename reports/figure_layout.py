"""The layout of the report's figures: one column of axes, an optional suptitle on top and an
optional figure legend on the right, placed in one measurement pass of the renderer.

:func:`fit_layout` replaces matplotlib's constrained layout (a constraint solver run over two
passes of every axes' tight bounding box, ~40 % of a figure's time): it measures each axes'
decorations (tick labels, axis labels, title, notes) once, with the axes already near their
final place so the tick choice does not change, and sets the axes' positions so that every
text lies inside the canvas, the legend right of every axes, the rows apart.

:func:`text_outside` is the check the tests run on every figure of the report: the texts whose
rendered extent leaves the canvas, and the axes a legend overlaps. :func:`save_figure` lays a
figure out and writes its PNG (:func:`write_png`: 256 colours, a third of the full-colour file).
"""

from __future__ import annotations

from typing import Any

#: Resolution of the report's PNG figures [dots per inch].
DPI = 90
#: zlib level of the PNG files (palette images: small, quick to compress at any level).
PNG_COMPRESS_LEVEL = 9
#: Colours of a figure's PNG palette, chosen to cover the plot's colours (Pillow's maximum
#: coverage): over the paper report's figures no channel of a pixel is off the full-colour
#: plot by more than 17/255 (the antialiased edges), and the files are a third the size.
PNG_COLOURS = 256
#: Space [pt] kept between the canvas edge, the legend, the suptitle and the axes' decorations.
PAD_PT = 5.0
#: Measurements of the axes' decorations at most: place, check (and widen if the new axes
#: height changed a tick label's reach), check again.
MEASURES = 3
#: Initial margins [in] close to the final ones (left, bottom, top, gap between rows).
_GUESS_IN = (0.9, 0.5, 0.45, 0.15)


def fit_layout(fig: Any) -> None:
    """Place the axes of ``fig`` (one column, in creation order, top to bottom) so that every
    text stays inside the canvas, right of the axes the figure legends (anchored at the right
    edge, :func:`reports.figure_style.legend_outside`) and on top the suptitle."""
    axes = [ax for ax in fig.axes if ax.get_visible()]
    if not axes:
        return
    renderer = fig.canvas.get_renderer()
    width_px, height_px = fig.bbox.width, fig.bbox.height
    pad = PAD_PT * fig.dpi / 72.0
    legend_px = 0.0
    for legend in fig.legends:
        legend_px = max(legend_px, legend.get_window_extent(renderer).width + pad)
    title = getattr(fig, "_suptitle", None)
    title_px = 0.0
    if title is not None and title.get_text():
        title.set_y(1.0 - pad / height_px)
        title.set_verticalalignment("top")
        title_px = title.get_window_extent(renderer).height + pad

    dpi = fig.dpi
    left, bottom, top, gap = (g * dpi for g in _GUESS_IN)
    right, top = legend_px + pad, top + title_px
    gaps = [gap] * (len(axes) - 1) + [0.0]
    _place(axes, width_px, height_px, left, right, bottom, top, gaps)

    # the decorations of every axes, measured around its box; measured again after placing
    # the axes (a new height can change the ticks), widened if a label now reaches further
    have: tuple[Any, ...] = (left, right, bottom, top, gaps)
    for k in range(MEASURES):
        over = [_overhang(ax, renderer) for ax in axes]
        need: tuple[Any, ...] = (
            max(o[0] for o in over) + pad,
            max(o[1] for o in over) + legend_px + pad,
            over[-1][2] + pad,
            over[0][3] + title_px + pad,
            [over[i][2] + over[i + 1][3] + pad for i in range(len(axes) - 1)] + [0.0],
        )
        if k > 0 and _fits(need, have):
            return
        if k > 0:
            need = (
                *(max(n, h) for n, h in zip(need[:4], have[:4], strict=True)),
                [max(n, h) for n, h in zip(need[4], have[4], strict=True)],
            )
        have = need
        _place(axes, width_px, height_px, *need)


def _overhang(ax: Any, renderer: Any) -> tuple[float, float, float, float]:
    """How far [px] the decorations of ``ax`` reach beyond its box: left, right, bottom, top."""
    box = ax.get_window_extent(renderer)
    tight = ax.get_tightbbox(renderer)
    return (
        max(box.x0 - tight.x0, 0.0),
        max(tight.x1 - box.x1, 0.0),
        max(box.y0 - tight.y0, 0.0),
        max(tight.y1 - box.y1, 0.0),
    )


def _fits(need: tuple[Any, ...], have: tuple[Any, ...]) -> bool:
    """Whether the margins and gaps ``have`` [px] hold what the decorations ``need``."""
    fits = all(n <= h + 0.25 for n, h in zip(need[:4], have[:4], strict=True))
    return fits and all(n <= h + 0.25 for n, h in zip(need[4], have[4], strict=True))


def _place(
    axes: list[Any],
    width_px: float,
    height_px: float,
    left: float,
    right: float,
    bottom: float,
    top: float,
    gaps: list[float],
) -> None:
    """Stack ``axes`` top to bottom between the margins [px], ``gaps[i]`` [px] below axes i."""
    rows = len(axes)
    free = height_px - top - bottom - sum(gaps[: rows - 1])
    row_px = max(free / rows, 1.0)
    w = max(width_px - left - right, 1.0) / width_px
    y = height_px - top
    for i, ax in enumerate(axes):
        y -= row_px
        ax.set_position((left / width_px, y / height_px, w, row_px / height_px))
        y -= gaps[i]


def save_figure(fig: Any, path: Any) -> None:
    """Lay ``fig`` out (:func:`fit_layout`) and write it to ``path`` as PNG at :data:`DPI`."""
    fig.set_dpi(DPI)
    fit_layout(fig)
    write_png(fig, path, dpi=DPI)


def write_png(fig: Any, path: Any, **savefig: Any) -> None:
    """Write ``fig`` to ``path`` as a palette PNG of :data:`PNG_COLOURS` colours, no dither
    (``savefig``: matplotlib's ``savefig`` arguments, e.g. ``dpi``, ``bbox_inches``)."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", pil_kwargs={"compress_level": 0}, **savefig)
    buffer.seek(0)
    with Image.open(buffer) as image:
        rgb = image.convert("RGB")
    palette = rgb.quantize(PNG_COLOURS, method=Image.Quantize.MAXCOVERAGE, dither=Image.Dither.NONE)
    palette.save(path, format="PNG", compress_level=PNG_COMPRESS_LEVEL)


def text_outside(fig: Any, tolerance_px: float = 0.5) -> list[str]:
    """What breaks the layout of ``fig`` once drawn: every axes with its decorations (tick and
    axis labels, title, notes), figure text and legend whose rendered extent leaves the canvas
    (by more than ``tolerance_px``), a legend over an axes and two axes (with their labels) that
    overlap; empty for a good figure."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    problems = []
    axes = [ax for ax in fig.axes if ax.get_visible()]
    items: list[tuple[str, Any]] = [(f"axes {i} with its labels", ax.get_tightbbox(renderer))
                                    for i, ax in enumerate(axes)]  # fmt: skip
    texts = [t for t in fig.texts if t.get_visible() and t.get_text().strip()]
    title = getattr(fig, "_suptitle", None)
    if title is not None and title.get_visible() and title.get_text().strip():
        texts.append(title)
    items += [(f"text {t.get_text()!r}", t.get_window_extent(renderer)) for t in texts]
    items += [(f"legend {i}", g.get_window_extent(renderer)) for i, g in enumerate(fig.legends)]
    for what, box in items:
        if (
            box.x0 < canvas.x0 - tolerance_px
            or box.y0 < canvas.y0 - tolerance_px
            or box.x1 > canvas.x1 + tolerance_px
            or box.y1 > canvas.y1 + tolerance_px
        ):
            problems.append(f"{what} at {tuple(box.bounds)} leaves the canvas {canvas.bounds}")
    tight = [box for what, box in items[: len(axes)]]
    for i, legend in enumerate(fig.legends):
        box = legend.get_window_extent(renderer)
        problems += [
            f"legend {i} overlaps axes {j}" for j, t in enumerate(tight) if box.overlaps(t)
        ]
    problems += [
        f"axes {j} overlaps axes {j + 1}" for j in range(len(tight) - 1)
        if tight[j].overlaps(tight[j + 1])
    ]  # fmt: skip
    return problems
