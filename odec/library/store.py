"""The particle shape library: one SQLite file of samples, grains, descriptors and clumps.

The file is the standard library's SQLite, so a user can copy it, open it in any SQLite tool, or mail it. The schema
is versioned (``PRAGMA user_version``) and migrated forward on open; a file from a newer odec is refused rather than
guessed at. Foreign keys are on. Every write is one ``BEGIN IMMEDIATE`` transaction, so two processes adding to one
library queue for the write lock (WAL journal, a generous busy timeout) and an interrupted write leaves nothing.

Built-in rows (the dissertation's tables, ``builtin = 1``) are seeded when a library is created and are read-only:
triggers refuse to change or delete them.
"""

import hashlib
import json
import math
import os
import sqlite3
import zlib
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import InputError
from ..validation import no_control_characters, positive_integer, positive_number
from .seed import builtin_rows

SCHEMA_VERSION = 1
BUILTIN_DATA_VERSION = "1"
BUSY_TIMEOUT_S = 120.0

_SCHEMA_1 = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE samples (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE COLLATE NOCASE,
    location TEXT NOT NULL DEFAULT '',
    origin_type TEXT NOT NULL DEFAULT 'not stated',
    d50_mm REAL CHECK (d50_mm IS NULL OR d50_mm > 0),
    d10_mm REAL CHECK (d10_mm IS NULL OR d10_mm > 0),
    cu REAL CHECK (cu IS NULL OR cu >= 1),
    sample_size INTEGER CHECK (sample_size IS NULL OR sample_size > 0),
    source TEXT NOT NULL,
    builtin INTEGER NOT NULL DEFAULT 0,
    created TEXT NOT NULL
);
CREATE TABLE aliases (
    alias TEXT PRIMARY KEY COLLATE NOCASE,
    sample_id INTEGER NOT NULL REFERENCES samples(id) ON DELETE CASCADE
);
CREATE TABLE sample_facts (
    id INTEGER PRIMARY KEY,
    sample_id INTEGER NOT NULL REFERENCES samples(id) ON DELETE CASCADE,
    quantity TEXT NOT NULL,
    value REAL NOT NULL,
    source TEXT NOT NULL,
    builtin INTEGER NOT NULL DEFAULT 0,
    UNIQUE (sample_id, quantity, source)
);
CREATE TABLE grains (
    id INTEGER PRIMARY KEY,
    sample_id INTEGER NOT NULL REFERENCES samples(id) ON DELETE CASCADE,
    dimension INTEGER NOT NULL CHECK (dimension IN (2, 3)),
    voxel_size_mm REAL NOT NULL CHECK (voxel_size_mm > 0),
    mask_shape TEXT NOT NULL,
    mask BLOB NOT NULL,
    mask_sha256 TEXT NOT NULL,
    voxel_count INTEGER NOT NULL CHECK (voxel_count > 0),
    equivalent_diameter_mm REAL NOT NULL CHECK (equivalent_diameter_mm > 0),
    source_file TEXT NOT NULL,
    source_sha256 TEXT NOT NULL,
    region_label INTEGER NOT NULL,
    origin TEXT NOT NULL,
    load_settings TEXT NOT NULL,
    load_settings_sha256 TEXT NOT NULL,
    created TEXT NOT NULL,
    UNIQUE (sample_id, source_sha256, region_label, load_settings_sha256)
);
CREATE INDEX grains_by_source ON grains (source_sha256);
CREATE TABLE descriptors (
    id INTEGER PRIMARY KEY,
    grain_id INTEGER NOT NULL REFERENCES grains(id) ON DELETE CASCADE,
    descriptor_set TEXT NOT NULL,
    odec_version TEXT NOT NULL,
    vals TEXT NOT NULL,
    created TEXT NOT NULL,
    UNIQUE (grain_id, descriptor_set, odec_version)
);
CREATE TABLE clumps (
    id INTEGER PRIMARY KEY,
    sample_id INTEGER NOT NULL REFERENCES samples(id) ON DELETE CASCADE,
    grain_id INTEGER REFERENCES grains(id) ON DELETE CASCADE,
    dimension INTEGER NOT NULL CHECK (dimension IN (2, 3)),
    method TEXT NOT NULL,
    settings TEXT NOT NULL,
    settings_sha256 TEXT NOT NULL,
    coverage_target REAL,
    coverage_achieved REAL,
    n_spheres INTEGER NOT NULL CHECK (n_spheres >= 1),
    spheres TEXT NOT NULL,
    volume_unit REAL NOT NULL CHECK (volume_unit > 0),
    area_unit REAL,
    inertia_unit TEXT NOT NULL,
    equivalent_diameter_mm REAL,
    source TEXT NOT NULL,
    builtin INTEGER NOT NULL DEFAULT 0,
    odec_version TEXT NOT NULL,
    created TEXT NOT NULL,
    UNIQUE (grain_id, settings_sha256)
);
CREATE INDEX clumps_by_sample ON clumps (sample_id, dimension);
"""

_FROZEN_TABLES = ("samples", "sample_facts", "clumps")


def _frozen_triggers():
    """Triggers refusing changes to built-in rows (except while odec itself re-seeds them)."""
    sql = []
    unlocked = "EXISTS (SELECT 1 FROM meta WHERE key = 'reseeding')"
    for table in _FROZEN_TABLES:
        for action in ("UPDATE", "DELETE"):
            sql.append(f"CREATE TRIGGER {table}_builtin_{action.lower()} BEFORE {action} ON {table} "
                       f"WHEN OLD.builtin = 1 AND NOT {unlocked} "
                       f"BEGIN SELECT RAISE(ABORT, 'built-in {table} rows are read-only'); END;")
    return "\n".join(sql)


MIGRATIONS = {1: _SCHEMA_1 + _frozen_triggers()}

_FORBIDDEN_NAME_CHARACTERS = set('/\\"\'`')


def check_sample_name(name):
    """A sample name that is safe as a file name, a web page and a LIGGGHTS comment.

    Parameters
    ----------
    name : str

    Returns
    -------
    str

    Raises
    ------
    InputError
        For a name with path separators or quotes, leading or trailing spaces, or more than 80 characters.

    Examples
    --------
    >>> check_sample_name("Daytona Beach")
    'Daytona Beach'
    >>> check_sample_name("a/b")
    Traceback (most recent call last):
    ...
    odec.errors.InputError: sample name 'a/b' holds /: names may not hold path separators or quotes
    """
    text = no_control_characters("sample name", name)
    bad = sorted(_FORBIDDEN_NAME_CHARACTERS & set(text))
    if bad:
        raise InputError(f"sample name {text!r} holds {' '.join(bad)}: names may not hold path separators or quotes")
    if text != text.strip() or not text or text in (".", "..") or len(text) > 80:
        raise InputError(f"sample name {text!r} must be 1-80 characters without leading or trailing spaces")
    return text


def default_library_path():
    """Where the library lives: ``$ODEC_LIBRARY``, else ``$XDG_DATA_HOME/odec/library.sqlite``.

    ``$XDG_DATA_HOME`` defaults to ``~/.local/share``.

    Returns
    -------
    path

    Examples
    --------
    >>> import os
    >>> os.environ["ODEC_LIBRARY"] = "/tmp/my-library.sqlite"
    >>> str(default_library_path())
    '/tmp/my-library.sqlite'
    >>> del os.environ["ODEC_LIBRARY"]
    """
    if os.environ.get("ODEC_LIBRARY"):
        return Path(os.environ["ODEC_LIBRARY"])
    base = Path(os.environ.get("XDG_DATA_HOME") or Path.home() / ".local" / "share")
    return base / "odec" / "library.sqlite"


def now():
    """The time now, UTC, to the second, in ISO 8601 (the library's time stamps).

    Returns
    -------
    str

    Examples
    --------
    >>> now().endswith("+00:00")
    True
    """
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def encode_mask(mask):
    """A boolean array as stored in the library: its shape, its packed bits compressed, and a checksum.

    Parameters
    ----------
    mask : ndarray of bool

    Returns
    -------
    shape_json : str
    blob : bytes
        zlib-compressed packed bits.
    sha256 : str
        Of the shape and the bits.

    Examples
    --------
    >>> import numpy as np
    >>> shape, blob, digest = encode_mask(np.eye(3, dtype=bool))
    >>> shape, len(digest)
    ('[3, 3]', 64)
    """
    mask = np.ascontiguousarray(mask, dtype=bool)
    packed = np.packbits(mask, axis=None).tobytes()
    shape = json.dumps(list(mask.shape))
    digest = hashlib.sha256(shape.encode() + packed).hexdigest()
    return shape, zlib.compress(packed, 6), digest


def decode_mask(shape_json, blob):
    """The boolean array that `encode_mask` stored.

    Parameters
    ----------
    shape_json : str
        The array's shape as JSON.
    blob : bytes
        The zlib-compressed packed bits.

    Returns
    -------
    ndarray of bool

    Examples
    --------
    >>> import numpy as np
    >>> shape, blob, _ = encode_mask(np.eye(3, dtype=bool))
    >>> decode_mask(shape, blob).astype(int).tolist()
    [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    """
    shape = tuple(json.loads(shape_json))
    bits = np.unpackbits(np.frombuffer(zlib.decompress(blob), dtype=np.uint8), count=int(np.prod(shape)))
    return bits.astype(bool).reshape(shape)


def json_values(values):
    """A dict of numbers and strings as JSON with sorted keys, NaN and infinities stored as null.

    Parameters
    ----------
    values : dict

    Returns
    -------
    str

    Examples
    --------
    >>> json_values({"b": float("nan"), "a": 1.5})
    '{"a": 1.5, "b": null}'
    """
    clean = {}
    for key, value in values.items():
        if isinstance(value, (np.floating, float)):
            value = float(value)
            clean[key] = value if math.isfinite(value) else None
        elif isinstance(value, (np.integer,)):
            clean[key] = int(value)
        elif isinstance(value, (np.bool_,)):
            clean[key] = bool(value)
        else:
            clean[key] = value
    return json.dumps(clean, sort_keys=True)


def settings_hash(settings):
    """sha256 of a settings dict, floats written canonically (repr of float), keys sorted.

    The same settings hash alike whatever the order of their keys.

    Parameters
    ----------
    settings : dict

    Returns
    -------
    str
        64 hexadecimal digits.

    Examples
    --------
    >>> settings_hash({"coverage": 0.95, "method": "greedy"}) == settings_hash({"method": "greedy", "coverage": 0.95})
    True
    """
    def canonical(value):
        if isinstance(value, (float, np.floating)):
            return repr(float(value))
        if isinstance(value, dict):
            return {k: canonical(v) for k, v in sorted(value.items())}
        if isinstance(value, (list, tuple)):
            return [canonical(v) for v in value]
        return value
    return hashlib.sha256(json.dumps(canonical(settings), sort_keys=True).encode()).hexdigest()


class ShapeLibrary:
    """An open library file. ``readonly=True`` opens it without write access (and without creating it).

    Use as a context manager, or call `close`.
    """

    def __init__(self, path=None, *, readonly=False):
        self.path = Path(path) if path is not None else default_library_path()
        self.readonly = readonly
        if str(self.path) == ":memory:":  # the built-in data alone, for reading where nothing may be written
            self.db = sqlite3.connect(":memory:", isolation_level=None)
        elif readonly:
            if not self.path.exists():
                raise InputError(f"library {str(self.path)!r} does not exist")
            self.db = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True, timeout=BUSY_TIMEOUT_S,
                                      isolation_level=None)
        else:
            if self.path.exists() and not os.access(self.path, os.W_OK):
                raise InputError(f"library {str(self.path)!r} is read-only; open it for reading only, or copy it")
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if not os.access(self.path.parent, os.W_OK):
                raise InputError(f"cannot write in {str(self.path.parent)!r}, where library "
                                 f"{self.path.name!r} lives")
            self.db = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        self.db.row_factory = sqlite3.Row
        try:
            self.db.execute("PRAGMA foreign_keys = ON")
            self._check_is_library()
            if not readonly:
                self.db.execute("PRAGMA journal_mode = WAL")
                self._migrate()
                self._seed_builtin()
        except sqlite3.DatabaseError as error:
            self.db.close()
            raise InputError(f"{str(self.path)!r} is not an odec shape library ({error})") from None
        except BaseException:
            self.db.close()
            raise

    # -- lifecycle -------------------------------------------------------------------------------------------------
    def close(self):
        """Close the database connection.

        Returns
        -------
        None
        """
        self.db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def transaction(self):
        """``with library.transaction(): ...``: one immediate (write-locked) transaction, rolled back on error.

        Returns
        -------
        context manager
        """
        return _Transaction(self.db)

    @property
    def schema_version(self):
        return int(self.db.execute("PRAGMA user_version").fetchone()[0])

    def _check_is_library(self):
        version = self.schema_version
        tables = {r[0] for r in self.db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if version > SCHEMA_VERSION:
            raise InputError(f"library {str(self.path)!r} has schema version {version}, newer than this odec "
                             f"{__version__} understands ({SCHEMA_VERSION}); upgrade odec to open it")
        if version == 0 and tables:
            raise InputError(f"{str(self.path)!r} is an SQLite file but not an odec shape library "
                             f"(tables: {', '.join(sorted(tables))})")
        if self.readonly and version < SCHEMA_VERSION:
            raise InputError(f"library {str(self.path)!r} has schema version {version}; open it once for writing "
                             f"to migrate it to {SCHEMA_VERSION}")

    def _migrate(self):
        with self.transaction():
            version = self.schema_version  # re-read under the write lock: another process may have migrated
            for target in range(version + 1, SCHEMA_VERSION + 1):
                for statement in _statements(MIGRATIONS[target]):
                    self.db.execute(statement)
                self.db.execute(f"PRAGMA user_version = {target}")

    def _seed_builtin(self):
        row = self.db.execute("SELECT value FROM meta WHERE key = 'builtin_data'").fetchone()
        if row is not None and row[0] == BUILTIN_DATA_VERSION:
            return
        rows = builtin_rows()  # computing the built-in clumps' mass properties takes about a second
        with self.transaction():
            row = self.db.execute("SELECT value FROM meta WHERE key = 'builtin_data'").fetchone()
            if row is not None and row[0] == BUILTIN_DATA_VERSION:
                return
            self.db.execute("INSERT OR REPLACE INTO meta VALUES ('reseeding', '1')")
            for table in ("clumps", "sample_facts"):
                self.db.execute(f"DELETE FROM {table} WHERE builtin = 1")
            for sample in rows["samples"]:
                self.db.execute(
                    "INSERT INTO samples (name, location, origin_type, d50_mm, d10_mm, cu, sample_size, source, "
                    "builtin, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, 1, ?) ON CONFLICT (name) DO UPDATE SET "
                    "location = excluded.location, origin_type = excluded.origin_type, d50_mm = excluded.d50_mm, "
                    "d10_mm = excluded.d10_mm, cu = excluded.cu, sample_size = excluded.sample_size, "
                    "source = excluded.source, builtin = 1",
                    (sample.name, sample.location, sample.origin_type, sample.d50_mm, sample.d10_mm, sample.cu,
                     sample.sample_size, sample.source, now()))
            ids = {r["name"]: r["id"] for r in self.db.execute("SELECT id, name FROM samples WHERE builtin = 1")}
            for alias, name in rows["aliases"].items():
                self.db.execute("INSERT OR REPLACE INTO aliases VALUES (?, ?)", (alias, ids[name]))
            for fact in rows["facts"]:
                self.db.execute("INSERT INTO sample_facts (sample_id, quantity, value, source, builtin) "
                                "VALUES (?, ?, ?, ?, 1)", (ids[fact.sample], fact.quantity, fact.value, fact.source))
            for clump in rows["clumps"]:
                self._insert_clump(ids[clump["sample"]], None, clump, builtin=True)
            self.db.execute("INSERT OR REPLACE INTO meta VALUES ('builtin_data', ?)", (BUILTIN_DATA_VERSION,))
            self.db.execute("DELETE FROM meta WHERE key = 'reseeding'")

    # -- samples ---------------------------------------------------------------------------------------------------
    def sample_id(self, name):
        """The id of sample ``name`` (or any of its aliases, case-insensitive), or None.

        Parameters
        ----------
        name : str

        Returns
        -------
        int or None
        """
        text = check_sample_name(name)
        row = self.db.execute("SELECT id FROM samples WHERE name = ?", (text,)).fetchone()
        if row is None:
            row = self.db.execute("SELECT sample_id FROM aliases WHERE alias = ?", (text,)).fetchone()
        return None if row is None else int(row[0])

    def sample(self, name):
        """The sample row of ``name`` (or an alias).

        Parameters
        ----------
        name : str

        Returns
        -------
        dict

        Raises
        ------
        InputError
            For an unknown sample, listing near names.
        """
        sample_id = self.sample_id(name)
        if sample_id is None:
            known = [r[0] for r in self.db.execute("SELECT name FROM samples ORDER BY name")]
            close = [k for k in known if name.lower()[:4] in k.lower()] or known[:8]
            raise InputError(f"no sample {name!r} in library {str(self.path)!r}; did you mean: "
                             f"{', '.join(close)}?")
        return dict(self.db.execute("SELECT * FROM samples WHERE id = ?", (sample_id,)).fetchone())

    def samples(self):
        """Every sample with its counts of grains and clumps, by name.

        Returns
        -------
        list of dict
        """
        rows = self.db.execute(
            "SELECT s.*, (SELECT COUNT(*) FROM grains g WHERE g.sample_id = s.id) AS grains, "
            "(SELECT COUNT(*) FROM clumps c WHERE c.sample_id = s.id AND c.dimension = 2) AS clumps_2d, "
            "(SELECT COUNT(*) FROM clumps c WHERE c.sample_id = s.id AND c.dimension = 3) AS clumps_3d "
            "FROM samples s ORDER BY s.name")
        return [dict(r) for r in rows]

    def facts(self, sample_id):
        """The numbers the dissertation's tables print about a sample (quantity, value, source), sorted.

        Parameters
        ----------
        sample_id : int

        Returns
        -------
        list of dict
        """
        return [dict(r) for r in self.db.execute(
            "SELECT quantity, value, source FROM sample_facts WHERE sample_id = ? ORDER BY quantity, source",
            (sample_id,))]

    def create_sample(self, name, *, location="", origin_type="not stated", d50_mm=None, d10_mm=None, cu=None,
                      sample_size=None):
        """Add a user sample.

        Parameters
        ----------
        name : str
        location, origin_type : str, optional
        d50_mm, d10_mm : float, optional
            Sizes (mm).
        cu : float, optional
            Uniformity coefficient D60 / D10 (>= 1).
        sample_size : int, optional
            Grains measured.

        Returns
        -------
        int
            The new sample's id.

        Raises
        ------
        InputError
            When the name (or an alias) is taken, or a value is out of range.
        """

        name = check_sample_name(name)
        location = no_control_characters("sample location", location)
        origin_type = no_control_characters("sample origin type", origin_type)
        values = {}
        for key, value in (("d50_mm", d50_mm), ("d10_mm", d10_mm), ("cu", cu)):
            values[key] = None if value is None else positive_number(f"sample {key}", value)
        if values["cu"] is not None and values["cu"] < 1:
            raise InputError(f"sample cu (D60/D10) must be >= 1, got {cu!r}")
        size = None if sample_size is None else positive_integer("sample size", sample_size)
        with self.transaction():
            if self.sample_id(name) is not None:
                raise InputError(f"sample {name!r} already exists in {str(self.path)!r}")
            cursor = self.db.execute(
                "INSERT INTO samples (name, location, origin_type, d50_mm, d10_mm, cu, sample_size, source, "
                "created) VALUES (?, ?, ?, ?, ?, ?, ?, 'user', ?)",
                (name, location, origin_type, values["d50_mm"], values["d10_mm"], values["cu"], size, now()))
            return int(cursor.lastrowid)

    # -- grains ----------------------------------------------------------------------------------------------------
    def find_grain(self, sample_id, source_sha256, label, load_settings_sha256):
        """The id of a sample's grain from a source file's content, region and load settings, or None.

        Parameters
        ----------
        sample_id : int
        source_sha256 : str
        label : int
            The region's label in the file.
        load_settings_sha256 : str

        Returns
        -------
        int or None
        """
        row = self.db.execute(
            "SELECT id FROM grains WHERE sample_id = ? AND source_sha256 = ? AND region_label = ? AND "
            "load_settings_sha256 = ?", (sample_id, source_sha256, label, load_settings_sha256)).fetchone()
        return None if row is None else int(row[0])

    def source_elsewhere(self, sample_id, source_sha256):
        """The name of another sample already holding grains from this source file's content, or None.

        Parameters
        ----------
        sample_id : int
        source_sha256 : str

        Returns
        -------
        str or None
        """
        row = self.db.execute(
            "SELECT s.name FROM grains g JOIN samples s ON s.id = g.sample_id WHERE g.source_sha256 = ? AND "
            "g.sample_id != ? LIMIT 1", (source_sha256, sample_id)).fetchone()
        return None if row is None else row[0]

    def has_descriptors(self, grain_id, descriptor_set):
        """Whether a grain has a descriptor set computed by this version of odec.

        Parameters
        ----------
        grain_id : int
        descriptor_set : str
            For example ``"2d"`` or ``"3d-sh20"``.

        Returns
        -------
        bool
        """
        return self.db.execute("SELECT 1 FROM descriptors WHERE grain_id = ? AND descriptor_set = ? AND "
                               "odec_version = ?", (grain_id, descriptor_set, __version__)).fetchone() is not None

    def has_clump(self, grain_id, clump_settings_sha256):
        """Whether a grain has a clump made with these settings.

        Parameters
        ----------
        grain_id : int
        clump_settings_sha256 : str

        Returns
        -------
        bool
        """
        return self.db.execute("SELECT 1 FROM clumps WHERE grain_id = ? AND settings_sha256 = ?",
                               (grain_id, clump_settings_sha256)).fetchone() is not None

    def insert_grain(self, sample_id, record):
        """Insert a grain with its descriptors and clump in one transaction.

        A grain already present (same sample, source, region and load settings) keeps its row; only its missing
        descriptors or clump are added.

        Parameters
        ----------
        sample_id : int
        record : GrainRecord
            `odec.library.ingest.GrainRecord`.

        Returns
        -------
        grain_id : int
        added : list of str
            What was new ("grain", "descriptors", "clump").
        """
        added = []
        with self.transaction():
            grain_id = self.find_grain(sample_id, record.source_sha256, record.label, record.load_settings_sha256)
            if grain_id is None:
                shape, blob, digest = encode_mask(record.mask)
                cursor = self.db.execute(
                    "INSERT INTO grains (sample_id, dimension, voxel_size_mm, mask_shape, mask, mask_sha256, "
                    "voxel_count, equivalent_diameter_mm, source_file, source_sha256, region_label, origin, "
                    "load_settings, load_settings_sha256, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                    "?, ?)",
                    (sample_id, record.dimension, record.voxel_size_mm, shape, blob, digest, int(record.mask.sum()),
                     record.equivalent_diameter_mm, record.source_file, record.source_sha256, record.label,
                     json.dumps(list(record.origin)), json.dumps(record.load_settings, sort_keys=True),
                     record.load_settings_sha256, now()))
                grain_id = int(cursor.lastrowid)
                added.append("grain")
            if record.descriptors is not None and not self.has_descriptors(grain_id, record.descriptor_set):
                self.db.execute("INSERT INTO descriptors (grain_id, descriptor_set, odec_version, vals, created) "
                                "VALUES (?, ?, ?, ?, ?)", (grain_id, record.descriptor_set, __version__,
                                                           json_values(record.descriptors), now()))
                added.append("descriptors")
            if record.clump is not None and not self.has_clump(grain_id, record.clump["settings_sha256"]):
                self._insert_clump(sample_id, grain_id, record.clump)
                added.append("clump")
        return grain_id, added

    def _insert_clump(self, sample_id, grain_id, clump, *, builtin=False):
        self.db.execute(
            "INSERT INTO clumps (sample_id, grain_id, dimension, method, settings, settings_sha256, coverage_target, "
            "coverage_achieved, n_spheres, spheres, volume_unit, area_unit, inertia_unit, equivalent_diameter_mm, "
            "source, builtin, odec_version, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (sample_id, grain_id, clump["dimension"], clump["method"], json.dumps(clump["settings"], sort_keys=True),
             clump["settings_sha256"], clump["coverage_target"], clump["coverage_achieved"], len(clump["spheres"]),
             json.dumps(clump["spheres"]), clump["volume_unit"], clump["area_unit"], json.dumps(clump["inertia_unit"]),
             clump["equivalent_diameter_mm"], clump["source"], int(builtin), __version__, now()))

    def grains(self, sample_id, *, dimension=None):
        """Grain rows of a sample (without masks), by id.

        Parameters
        ----------
        sample_id : int
        dimension : {2, 3}, optional

        Returns
        -------
        list of dict
        """
        sql = ("SELECT id, sample_id, dimension, voxel_size_mm, mask_shape, voxel_count, equivalent_diameter_mm, "
               "source_file, source_sha256, region_label, origin, load_settings, created FROM grains "
               "WHERE sample_id = ?")
        args = [sample_id]
        if dimension is not None:
            sql += " AND dimension = ?"
            args.append(int(dimension))
        return [dict(r) for r in self.db.execute(sql + " ORDER BY id", args)]

    def grain_mask(self, grain_id):
        """A grain's mask.

        Parameters
        ----------
        grain_id : int

        Returns
        -------
        ndarray of bool

        Raises
        ------
        InputError
            For an unknown grain.
        """
        row = self.db.execute("SELECT mask_shape, mask FROM grains WHERE id = ?", (grain_id,)).fetchone()
        if row is None:
            raise InputError(f"no grain {grain_id} in library {str(self.path)!r}")
        return decode_mask(row["mask_shape"], row["mask"])

    def descriptor_sets(self, sample_id, *, dimension=None):
        """The descriptor sets (e.g. "2d", "3d-sh20") computed for a sample's grains, sorted.

        Parameters
        ----------
        sample_id : int
        dimension : {2, 3}, optional

        Returns
        -------
        list of str
        """
        sql = ("SELECT DISTINCT d.descriptor_set FROM descriptors d JOIN grains g ON g.id = d.grain_id "
               "WHERE g.sample_id = ?")
        args = [sample_id]
        if dimension is not None:
            sql += " AND g.dimension = ?"
            args.append(int(dimension))
        return [r[0] for r in self.db.execute(sql + " ORDER BY d.descriptor_set", args)]

    def descriptor_table(self, sample_id, descriptor_set):
        """One descriptor set of a sample's grains.

        Parameters
        ----------
        sample_id : int
        descriptor_set : str

        Returns
        -------
        DataFrame
            Grain id, source file, region, odec version, then the descriptors (NaN where not defined).
        """
        import pandas as pd

        rows = []
        for r in self.db.execute(
                "SELECT d.grain_id, g.source_file, g.region_label, d.odec_version, d.vals FROM descriptors d "
                "JOIN grains g ON g.id = d.grain_id WHERE g.sample_id = ? AND d.descriptor_set = ? ORDER BY "
                "d.grain_id, d.odec_version", (sample_id, descriptor_set)):
            values = {k: (np.nan if v is None else v) for k, v in json.loads(r["vals"]).items()}
            rows.append({"grain_id": r["grain_id"], "source_file": r["source_file"], "region": r["region_label"],
                         "odec_version": r["odec_version"], **values})
        return pd.DataFrame(rows)

    def clumps(self, sample_id, *, dimension=None):
        """Clump rows of a sample, built-in first (in table order), then by id; spheres and inertia decoded.

        Parameters
        ----------
        sample_id : int
        dimension : {2, 3}, optional

        Returns
        -------
        list of dict
        """
        sql = "SELECT * FROM clumps WHERE sample_id = ?"
        args = [sample_id]
        if dimension is not None:
            sql += " AND dimension = ?"
            args.append(int(dimension))
        out = []
        for r in self.db.execute(sql + " ORDER BY builtin DESC, id", args):
            row = dict(r)
            row["spheres"] = np.asarray(json.loads(row["spheres"]), dtype=float)
            row["inertia_unit"] = np.asarray(json.loads(row["inertia_unit"]), dtype=float)
            row["settings"] = json.loads(row["settings"])
            out.append(row)
        return out

    def integrity_problems(self):
        """SQLite's integrity and foreign-key checks, plus odec's: every grain has its descriptors and a clump.

        Returns
        -------
        list of str
            Empty for a sound library.
        """
        problems = [r[0] for r in self.db.execute("PRAGMA integrity_check") if r[0] != "ok"]
        problems += [f"foreign key: {tuple(r)}" for r in self.db.execute("PRAGMA foreign_key_check")]
        for r in self.db.execute("SELECT g.id FROM grains g WHERE NOT EXISTS (SELECT 1 FROM descriptors d WHERE "
                                 "d.grain_id = g.id) OR NOT EXISTS (SELECT 1 FROM clumps c WHERE c.grain_id = g.id)"):
            problems.append(f"grain {r[0]} lacks its descriptors or clump")
        return problems


class _Transaction:
    def __init__(self, db):
        self.db = db
        self.outer = False

    def __enter__(self):
        if self.db.in_transaction:  # nested: the outer transaction commits
            self.outer = True
            return self
        try:
            self.db.execute("BEGIN IMMEDIATE")
        except sqlite3.OperationalError as error:
            _raise_if_readonly(error)
            raise
        return self

    def __exit__(self, exc_type, exc, tb):
        if self.outer:
            return False
        if exc_type is None:
            try:
                self.db.execute("COMMIT")
            except sqlite3.OperationalError as error:
                self.db.execute("ROLLBACK")
                _raise_if_readonly(error)
                raise
            return False
        self.db.execute("ROLLBACK")
        if isinstance(exc, sqlite3.OperationalError):
            _raise_if_readonly(exc)
        return False


def _raise_if_readonly(error):
    if "readonly" in str(error) or "read-only" in str(error):
        raise InputError(f"the library is read-only ({error}); nothing was written") from None


def _statements(script):
    """Split a schema script into statements (sqlite3.complete_statement keeps trigger bodies whole)."""
    statements, buffer = [], ""
    for line in script.splitlines(keepends=True):
        buffer += line
        if sqlite3.complete_statement(buffer):
            if buffer.strip():
                statements.append(buffer.strip())
            buffer = ""
    if buffer.strip():
        statements.append(buffer.strip())
    return statements


def open_library(path, *, write):
    """Open the library at ``path`` (default: `default_library_path`).

    Reading never needs write access: an existing file is opened read-only; a missing one is created with the
    built-in data when its folder is writable, and otherwise the built-in data is served from memory.

    Parameters
    ----------
    path : str or path, optional
    write : bool
        Open for writing (creating the file and its folder when missing).

    Returns
    -------
    ShapeLibrary

    Raises
    ------
    InputError
        For a file that is not an odec shape library.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> library = open_library(pathlib.Path(tempfile.mkdtemp()) / "library.sqlite", write=True)
    >>> library.sample("Daytona Beach")["d50_mm"], library.sample("Daytona Beach")["source"]
    (0.13, 'table 3.1')
    """
    target = Path(path) if path else default_library_path()
    if write:
        return ShapeLibrary(target)
    if target.exists():
        if _is_ready(target) or not os.access(target, os.W_OK):
            return ShapeLibrary(target, readonly=True)
        # an older schema is migrated, and a library another process is still creating and seeding is waited
        # for (the seeding holds the write lock): both need write access
        return ShapeLibrary(target)
    try:
        return ShapeLibrary(target)
    except (InputError, OSError):
        return ShapeLibrary(":memory:")


def _is_ready(path):
    """True when the library at ``path`` has the current schema and its built-in data is fully seeded."""
    try:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            if int(db.execute("PRAGMA user_version").fetchone()[0]) < SCHEMA_VERSION:
                return False
            meta = dict(db.execute("SELECT key, value FROM meta").fetchall())
            return meta.get("builtin_data") == BUILTIN_DATA_VERSION and "reseeding" not in meta
        finally:
            db.close()
    except sqlite3.DatabaseError as error:
        raise InputError(f"{str(path)!r} is not an odec shape library ({error})") from None
