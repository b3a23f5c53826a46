"""A campaign folder as a signac project, so signac, signac-dashboard and row can browse it.

Each run folder ``OUT/runs/<key>/`` holds ``signac_statepoint.json``: the run's canonical parameters (material,
dimension, normal stress, assembly, seed, protocol, key and every shear setting). signac names a job folder by
the MD5 of its state point, so ``OUT/workspace/<md5>`` is a symbolic link to the run folder, and
``OUT/.signac/config`` marks the project (schema 2). Nothing here imports signac: the layout is plain files.
"""

import hashlib
import json
import os
from pathlib import Path

from ..atomic import write_json_atomic, write_text_atomic

STATEPOINT = "signac_statepoint.json"


def statepoint(run):
    """The canonical parameters of a `PlannedRun` (JSON-ready), as its signac state point.

    Parameters
    ----------
    run : PlannedRun

    Returns
    -------
    dict
        key, label, material, dimension, stress, assembly, seed, protocol, settings and shape.
    """
    return {"key": run.key, "label": run.label, "material": run.material, "dimension": run.dimension,
            "sigma_kpa": run.sigma_kpa, "assembly": run.assembly, "seed": run.seed, "shape": run.shape.name,
            "protocol": run.settings.protocol, "settings": run.settings.as_dict()}


def job_id(point):
    """signac's job id of a state point: the MD5 of its JSON with sorted keys.

    Parameters
    ----------
    point : dict

    Returns
    -------
    str
        32 hexadecimal digits.

    Examples
    --------
    >>> job_id({"a": 1})
    '42b7b4f2921788ea14dac5566e6f06d0'
    """
    return hashlib.md5(json.dumps(point, sort_keys=True).encode()).hexdigest()


def write_workspace(campaign, runs):
    """Write the state point of every run whose folder exists and link it under ``OUT/workspace``.

    Parameters
    ----------
    campaign : Campaign
    runs : list of PlannedRun

    Returns
    -------
    int
        How many runs were linked.
    """
    out = Path(campaign.output)
    marker = out / ".signac" / "config"
    marker.parent.mkdir(parents=True, exist_ok=True)
    if not marker.exists():
        write_text_atomic(marker, "schema_version = 2\n")
    workspace = out / "workspace"
    workspace.mkdir(exist_ok=True)
    linked = 0
    for run in runs:
        folder = out / "runs" / run.key
        if not folder.is_dir():
            continue
        point = json.loads(json.dumps(statepoint(run)))  # as signac will read it back
        path = folder / STATEPOINT
        if not path.exists() or json.loads(path.read_text()) != point:
            write_json_atomic(path, point)
        link = workspace / job_id(point)
        target = Path("..") / "runs" / run.key
        if link.is_symlink() and os.readlink(link) == str(target):
            linked += 1
            continue
        if link.is_symlink() or link.exists():
            link.unlink()
        link.symlink_to(target, target_is_directory=True)
        linked += 1
    return linked
