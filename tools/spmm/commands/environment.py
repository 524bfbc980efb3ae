"""`spmm environment studio OUT`: write the project's studio environment (issue 15), the
equirectangular HDR map that lights the viewer's scenes by default (docs/environment.md).
`spmm environment lights MAP`: the median-cut lights the viewer makes of a map (the numpy twins
of src/environment/medianCut.js and environmentSampler.js)."""

from spmm.errors import SPMMError


def add_parser(sub):
    p = sub.add_parser(
        "environment",
        help="make the viewer's HDR environments (the studio)",
        description="Make an equirectangular HDR environment for the viewer (docs/environment.md).",
    )
    kinds = p.add_subparsers(dest="kind", required=True, metavar="KIND")
    s = kinds.add_parser(
        "studio",
        help="the default studio: a grey dome with softboxes",
        description="Write the studio environment: a neutral grey dome, brighter above than below, "
        "with a large softbox overhead, a key front-left-up, a fill on the right and a rim "
        "behind, scaled so that the integral of luminance over the sphere is π. Deterministic: "
        "the same width gives the same bytes (the viewer's src/environment/studio.hdr is "
        "width 1024).",
    )
    s.add_argument("out", help="the file to write: .hdr (Radiance RGBE) or .exr (half float)")
    s.add_argument(
        "--width", type=int, default=1024, help="texels around (even; height is half; default 1024)"
    )
    s.add_argument("--force", action="store_true", help="replace OUT if it exists (atomically)")
    s.set_defaults(run=run_studio)
    lights = kinds.add_parser(
        "lights",
        help="the median-cut lights the viewer makes of an environment",
        description="Print the directional lights the viewer lights SPMMs with under an "
        "environment (the median cut of Debevec 2005, docs/environment.md): each region's "
        "direction (world space at rotation 0: +y up, three's equirectangular convention), "
        "its colour (the exact integral of radiance x solid angle over the region) and its "
        "share of the map's energy; with --check-sampling, also the importance sampler's "
        "estimate of the map's integral over that many samples, against the exact one.",
    )
    lights.add_argument("map", help="an equirectangular .hdr or .exr, twice as wide as high")
    lights.add_argument(
        "--lights", type=int, default=16, help="how many (1-64; default 16, the viewer's)"
    )
    lights.add_argument("--json", metavar="OUT", help="also write the lights to this JSON file")
    lights.add_argument(
        "--check-sampling",
        type=int,
        default=0,
        metavar="N",
        help="also estimate the map's integral with N samples of the sampler (default 0: no)",
    )
    lights.set_defaults(run=run_lights)


def run_studio(args):
    import os

    from spmm.core.studio_environment import (
        MAX_WIDTH,
        MIN_WIDTH,
        luminance_integral,
        studio_environment,
    )
    from spmm.io.environment_io import environment_format, write_environment
    from spmm.io.output_policy import check_outputs

    environment_format(args.out)  # a bad extension is refused before any work
    if args.width % 2 or not MIN_WIDTH <= args.width <= MAX_WIDTH:
        raise SPMMError(
            f"--width: {args.width}; expected an even number in {MIN_WIDTH}…{MAX_WIDTH}"
        )
    check_outputs([args.out], force=args.force)
    rgb = studio_environment(args.width)
    write_environment(args.out, rgb)
    print(
        f"{args.out}: {rgb.shape[1]} × {rgb.shape[0]} studio environment, ∫ Y dω = "
        f"{luminance_integral(rgb):.4f}, {os.path.getsize(args.out)} bytes"
    )


def run_lights(args):
    import json

    import numpy as np

    from spmm.core.environment_sampling import environment_sampler
    from spmm.core.median_cut import map_integral, median_cut
    from spmm.io.atomic import atomic_file
    from spmm.io.environment_io import read_environment
    from spmm.io.output_policy import check_outputs

    if not 1 <= args.lights <= 64:
        raise SPMMError(f"--lights: {args.lights}; expected 1…64")
    if args.check_sampling < 0:
        raise SPMMError(f"--check-sampling: {args.check_sampling}; expected a count ≥ 0")
    if args.json:
        check_outputs([args.json], force=True)
    rgb = read_environment(args.map)
    lights = median_cut(rgb, args.lights)
    total = sum(light["weight"] for light in lights)
    print(f"{args.map}: {rgb.shape[1]} × {rgb.shape[0]}, {len(lights)} median-cut lights")
    print("   direction (x, y, z)          colour (r, g, b)             energy")
    for light in lights:
        d = ", ".join(f"{v:+.3f}" for v in light["direction"])
        c = ", ".join(f"{v:.4f}" for v in light["color"])
        print(f"   ({d})   ({c})   {100 * light['weight'] / total:5.1f} %")
    integral = np.asarray(map_integral(rgb))
    print(f"   integral of radiance × solid angle: ({', '.join(f'{v:.4f}' for v in integral)})")
    if args.check_sampling:
        sampler = environment_sampler(rgb, lights)
        estimate = np.zeros(3)
        for i in range(1, args.check_sampling + 1):
            estimate += np.sum([s["color"] for s in sampler.sample_lights(i)], axis=0)
        estimate /= args.check_sampling
        error = np.max(np.abs(estimate - integral) / np.maximum(integral, 1e-30))
        print(
            f"   sampled ({args.check_sampling} samples of {len(lights)} lights): "
            f"({', '.join(f'{v:.4f}' for v in estimate)}), largest relative error {error:.2e}"
        )
    if args.json:
        document = {
            "map": args.map,
            "width": rgb.shape[1],
            "height": rgb.shape[0],
            "lights": lights,
        }
        with atomic_file(args.json) as tmp, open(tmp, "w", encoding="utf-8") as f:
            f.write(json.dumps(document, indent=1) + "\n")
        print(f"wrote {args.json}")
