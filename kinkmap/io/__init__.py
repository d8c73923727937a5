"""Reading and writing kinkmap maps: xarray Datasets in netCDF4 files or zarr stores.

A kinkmap map is an :class:`xarray.Dataset` with this schema (format version 1):

* global attributes ``kinkmap_format = "kinkmap-map"``, ``kinkmap_format_version = 1``
  (int) and ``kinkmap_version`` (str);
* at least one data variable named ``regime`` or ``regime_<method>``: int8 codes of
  :mod:`kinkmap._codes` (the regime of seed Eq. 9's orbit), with attributes
  ``flag_values`` (int8 0..5) and ``flag_meanings`` (CF flag conventions);
* a data variable whose name starts with that of a flag or bool output of
  :mod:`kinkmap.variables` has its dtype: ``regime*`` and ``ebm_status*`` (the energy
  balance method's validity, seed Eq. 11) int8 with that output's ``flag_values`` and
  ``flag_meanings``, ``kink*`` bool; every other data variable is float64;
* ``units`` attributes in the scene's length unit ``l`` (``"1/l"`` for curvature) in
  memory; in a file (:mod:`~kinkmap.io.cf`) ``units`` are UDUNITS (metres where the
  map fixes ``l``, else ``"1"``) and ``scene_units`` keeps the unit in ``l``, bools
  carry CF flag attributes and coordinates no ``_FillValue``; :func:`open_map` reads
  the in-memory attributes back.

:func:`save_map` checks the schema, writes atomically (temporary file in the same
directory, fsync, :func:`os.replace`) and streams dask-backed data chunk by chunk;
:func:`open_map` checks the file and the schema and returns a loaded Dataset with the
file closed.

A path ending in ``.zarr`` (or an existing zarr directory) is a zarr (format 3) store
holding the same Dataset: every array compressed (blosc: bit shuffle, zstd) and
checksummed (the ``crc32c`` codec, checked on every read: a flipped byte is an error, not
another map), every chunk written even when it equals the fill value, and the group attribute
``kinkmap_complete = true`` written last. A store without it (a sweep still running, or
killed) or with a chunk missing is refused by :func:`open_map`, so a partial store never
opens as a map. Sweep stores (:mod:`kinkmap.checkpoint`) also hold ``kinkmap_done``, one
int8 flag per chunk, and a ``kinkmap_sweep`` attribute while the sweep runs; once complete
the array is gone and the record sits in the child group ``kinkmap_sweep`` (stores of
earlier versions keep both; :func:`open_map` drops them). int8 flag variables have fill
value -1, declared as ``_FillValue``, so plain xarray shows a chunk not yet written as NaN
(:func:`open_map` reads the codes unmasked); a complete store's metadata is consolidated.

In a netCDF file, bool variables are stored as int8 with the attribute ``dtype = "bool"``
(xarray's convention, decoded back to bool by xarray); int8 flag and bool variables are
written without ``_FillValue`` so that every code survives unmasked. Float variables
keep xarray's default ``_FillValue = NaN``.

The package, one concept per module, each below the ones that use it:

* :mod:`~kinkmap.io.schema`: the schema above, its check, flag codes decoded
  (:func:`regime_names`);
* :mod:`~kinkmap.io.cf`: the CF attributes of a file (:func:`encode_cf`,
  :func:`decode_cf`);
* :mod:`~kinkmap.io.keys`: job keys (:func:`job_key`, :func:`map_job`,
  :func:`mark_job`) and the one canonical hash (:func:`canonical_json`,
  :func:`canonical_digest`, :func:`array_digest`);
* :mod:`~kinkmap.io.temporary`: kinkmap's temporary names (:func:`temporary_path`,
  :func:`parse_temporary`, :func:`strip_temporaries`) and a dead process's removed;
* :mod:`~kinkmap.io.atomic`: atomic replacement of a file or a directory;
* :mod:`~kinkmap.io.streaming`: dask-backed data written chunk by chunk;
* :mod:`~kinkmap.io.netcdf`, :mod:`~kinkmap.io.zarr`: each format's writing, opening,
  job key, description and size on disk;
* :mod:`~kinkmap.io.formats`: one :class:`MapFormat` record per format
  (:data:`MAP_FORMATS`, :func:`map_format`);
* :mod:`~kinkmap.io.figures`: figure formats and the job key a figure carries;
* :mod:`~kinkmap.io.overwrite`: never replacing what the user has (:func:`check_output`,
  :func:`write_output`, :class:`OutputExistsError`);
* :mod:`~kinkmap.io.saving`, :mod:`~kinkmap.io.reading`: :func:`save_map`,
  :func:`save_netcdf`, :func:`save_csv`, :func:`open_map`.

Every name is imported from here (``from kinkmap.io import save_map``).
"""

from __future__ import annotations

from .atomic import replace_atomically, replace_directory
from .cf import decode as decode_cf
from .cf import encode as encode_cf
from .figures import FIGURE_FORMATS, figure_format, figure_metadata
from .formats import MAP_FORMATS, MapFormat, is_zarr_path, map_format
from .keys import (HASH_BLOCK, JOB_ATTR, array_digest, canonical_digest, canonical_json,
                   job_key, map_job, mark_job)
from .netcdf import open_netcdf
from .overwrite import (KEYED_FORMATS, OutputExistsError, check_distinct, check_output,
                        check_replace, describe_existing, file_job, special_file,
                        write_output)
from .reading import open_map
from .saving import save_csv, save_map, save_netcdf
from .schema import (FORMAT_NAME, FORMAT_VERSION, ZARR_COMPLETE, ZARR_DONE, ZARR_SWEEP,
                     regime_names)
from .temporary import (KinkmapFileWarning, parse_temporary, remove_stale_temporaries,
                        stale_temporaries, strip_temporaries, temporary_path)
from .zarr import mark_complete, sweep_record, zarr_encoding

__all__ = ["FORMAT_NAME", "FORMAT_VERSION", "save_map", "open_map", "regime_names",
           "is_zarr_path", "zarr_encoding", "ZARR_COMPLETE", "ZARR_DONE", "ZARR_SWEEP",
           "mark_complete", "sweep_record", "replace_directory", "replace_atomically", "OutputExistsError",
           "JOB_ATTR", "job_key", "map_job", "mark_job", "special_file", "check_distinct",
           "FIGURE_FORMATS", "figure_format", "KEYED_FORMATS",
           "temporary_path", "parse_temporary", "stale_temporaries", "remove_stale_temporaries",
           "KinkmapFileWarning", "file_job", "figure_metadata", "check_replace",
           "check_output", "write_output", "describe_existing", "array_digest", "HASH_BLOCK",
           "MapFormat", "MAP_FORMATS", "map_format", "canonical_json", "canonical_digest",
           "strip_temporaries", "open_netcdf", "save_netcdf", "save_csv", "encode_cf",
           "decode_cf"]
