"""Reads tractograms written by brain-volume-viewer's writers with the reference readers and
compares them with what was meant to be written.

    python check_written.py cases.json

cases.json (made by test/unit/loaders/writers-python.test.ts) lists cases:

    {"name", "kind": "trk" | "tck" | "trx", "file",
     "points": <float32 file, RAS+ mm, x y z per point>, "offsets": <uint32 file, n + 1 entries>,
     "tolerance_mm", "header": {...expected header fields...},
     "data_per_point" / "data_per_streamline" (TRK), "dps" / "dpv" / "groups" / "dpg" (TRX):
         {name: {"file", "components", "dtype"}} (groups: {name: <uint32 file>}),
     "positions_dtype" (TRX), "expect_fail": true for a negative control whose expectation is wrong}

TRK and TCK files are loaded with nibabel.streamlines.load (RAS+ mm), TRX files with
trx.trx_file_memmap.load. Prints one JSON report {"cases": [{"name", "checks": [...],
"failures": [...]}], "versions": {...}} and exits 0 when every normal case passed and every
negative control failed, 1 otherwise.
"""

import json
import os
import sys

import nibabel as nib
import numpy as np
import trx
import trx.trx_file_memmap as tmm


def load_array(base, name, dtype):
    return np.fromfile(os.path.join(base, name), dtype=dtype)


class Case:
    def __init__(self, spec, base):
        self.spec = spec
        self.base = base
        self.checks = []
        self.failures = []

    def check(self, name, ok, detail=''):
        self.checks.append(name)
        if not ok:
            self.failures.append(f'{name}: {detail}')

    def expected(self, key, dtype):
        return load_array(self.base, self.spec[key], dtype)


def compare_streamlines(case, data_rasmm, lengths, tolerance, exact=False):
    points = case.expected('points', '<f4').reshape(-1, 3)
    offsets = case.expected('offsets', '<u4').astype(np.int64)
    expected_lengths = np.diff(offsets)
    case.check('nb_streamlines', len(lengths) == len(expected_lengths), f'{len(lengths)} instead of {len(expected_lengths)}')
    case.check('total_points', int(np.sum(lengths)) == len(points), f'{int(np.sum(lengths))} instead of {len(points)}')
    same_lengths = len(lengths) == len(expected_lengths) and np.array_equal(np.asarray(lengths), expected_lengths)
    case.check('points_per_streamline', same_lengths, 'the streamline lengths differ')
    data = np.asarray(data_rasmm, dtype=np.float64).reshape(-1, 3)
    if data.shape != points.shape:
        case.check('coordinates_rasmm', False, f'shape {data.shape} instead of {points.shape}')
        return
    finite = np.isfinite(points)
    same_non_finite = np.array_equal(np.isfinite(data), finite)
    difference = float(np.max(np.abs(data[finite] - points[finite]))) if finite.any() else 0.0
    if exact:
        case.check('coordinates_rasmm_exact', same_non_finite and difference == 0.0, f'largest difference {difference} mm')
    else:
        case.check('coordinates_rasmm', same_non_finite and difference <= tolerance, f'largest difference {difference} mm (tolerance {tolerance})')


def compare_values(case, what, actual, spec):
    expected = load_array(case.base, spec['file'], '<f4')
    if spec.get('dtype') == 'float16':
        # Written as float16: compare with numpy's own float32 -> float16 rounding.
        expected = expected.astype(np.float16)
    expected = expected.astype(np.float64)
    got = np.asarray(actual, dtype=np.float64).reshape(-1)
    components = spec['components']
    shape_ok = np.asarray(actual).ndim <= 2 and (np.asarray(actual).ndim == 1 or np.asarray(actual).shape[-1] == components)
    case.check(f'{what}_shape', shape_ok and got.size == expected.size, f'shape {np.asarray(actual).shape}, {expected.size} values expected with {components} components')
    if got.size == expected.size:
        case.check(f'{what}_values', np.array_equal(got, expected, equal_nan=True), f'largest difference {np.nanmax(np.abs(got - expected)) if got.size else 0}')


def check_trk(case):
    tolerance = case.spec['tolerance_mm']
    obj = nib.streamlines.load(case.spec['file'])
    t = obj.tractogram
    compare_streamlines(case, t.streamlines.get_data(), t.streamlines._lengths, tolerance)
    header = obj.header
    want = case.spec['header']
    case.check('header_dimensions', list(map(int, header['dimensions'])) == want['dimensions'], f"{list(header['dimensions'])}")
    case.check('header_voxel_sizes', np.allclose(header['voxel_sizes'], want['voxel_sizes'], rtol=0, atol=1e-6), f"{list(header['voxel_sizes'])}")
    case.check('header_vox_to_ras', np.allclose(np.asarray(header['voxel_to_rasmm']).reshape(-1), want['vox_to_ras'], rtol=0, atol=1e-5), f"{np.asarray(header['voxel_to_rasmm']).tolist()}")
    order = header['voxel_order']
    order = order.decode('latin1') if isinstance(order, bytes) else str(order)
    case.check('header_voxel_order', order == want['voxel_order'], order)
    case.check('header_nb_streamlines', int(header['nb_streamlines']) == want['nb_streamlines'], f"{header['nb_streamlines']}")
    case.check('header_version', int(header['version']) == 2, f"{header['version']}")
    for kind, arrays in (('data_per_point', t.data_per_point), ('data_per_streamline', t.data_per_streamline)):
        specs = case.spec.get(kind, {})
        case.check(f'{kind}_names', sorted(arrays.keys()) == sorted(specs.keys()), f'{sorted(arrays.keys())} instead of {sorted(specs.keys())}')
        for name, spec in specs.items():
            if name in arrays:
                data = arrays[name]
                compare_values(case, f'{kind}[{name}]', data.get_data() if hasattr(data, 'get_data') else data, spec)


def check_tck(case):
    obj = nib.streamlines.load(case.spec['file'])
    t = obj.tractogram
    compare_streamlines(case, t.streamlines.get_data(), t.streamlines._lengths, 0, exact=True)
    header = obj.header
    case.check('header_count', int(header['count']) == case.spec['header']['count'], f"{header['count']}")
    case.check('header_datatype', header['datatype'] == 'Float32LE', header['datatype'])
    for key, value in case.spec['header'].get('fields', {}).items():
        case.check(f'header_field[{key}]', header.get(key) == value, repr(header.get(key)))


def check_trx(case):
    loaded = tmm.load(case.spec['file'])
    try:
        header = loaded.header
        want = case.spec['header']
        case.check('header_NB_STREAMLINES', int(header['NB_STREAMLINES']) == want['NB_STREAMLINES'], f"{header['NB_STREAMLINES']}")
        case.check('header_NB_VERTICES', int(header['NB_VERTICES']) == want['NB_VERTICES'], f"{header['NB_VERTICES']}")
        case.check('header_DIMENSIONS', list(map(int, header['DIMENSIONS'])) == want['DIMENSIONS'], f"{header['DIMENSIONS']}")
        case.check('header_VOXEL_TO_RASMM', np.array_equal(np.asarray(header['VOXEL_TO_RASMM'], dtype=np.float64).reshape(-1), np.asarray(want['VOXEL_TO_RASMM'], dtype=np.float64)), f"{header['VOXEL_TO_RASMM']}")
        if want['NB_STREAMLINES'] > 0 and want['NB_VERTICES'] > 0:
            positions = loaded.streamlines._data
            dtype = case.spec['positions_dtype']
            case.check('positions_dtype', positions.dtype == np.dtype(dtype), str(positions.dtype))
            expected = case.expected('points', '<f4').reshape(-1, 3)
            if dtype == 'float16':
                # numpy's own float32 -> float16 rounding of what was meant to be written.
                expected_rounded = expected.astype(np.float16)
                case.check('positions_float16_exact', positions.shape == expected_rounded.shape and np.array_equal(positions, expected_rounded, equal_nan=True), 'float16 positions differ from numpy\'s rounding')
                compare_streamlines(case, positions, loaded.streamlines._lengths, case.spec['tolerance_mm'])
            else:
                compare_streamlines(case, positions, loaded.streamlines._lengths, 0, exact=True)
            offsets = case.expected('offsets', '<u4')
            case.check('offsets', np.array_equal(np.asarray(loaded.streamlines._offsets, dtype=np.int64), offsets[:-1].astype(np.int64)), 'streamline starts differ')
        for kind, arrays in (('dps', loaded.data_per_streamline), ('dpv', loaded.data_per_vertex)):
            specs = case.spec.get(kind, {})
            case.check(f'{kind}_names', sorted(arrays.keys()) == sorted(specs.keys()), f'{sorted(arrays.keys())} instead of {sorted(specs.keys())}')
            for name, spec in specs.items():
                if name not in arrays:
                    continue
                data = arrays[name]
                data = data._data if hasattr(data, '_data') else data
                case.check(f'{kind}[{name}]_dtype', np.dtype(data.dtype).name == spec['dtype'], np.dtype(data.dtype).name)
                compare_values(case, f'{kind}[{name}]', data, spec)
        groups = case.spec.get('groups', {})
        case.check('group_names', sorted(loaded.groups.keys()) == sorted(groups.keys()), f'{sorted(loaded.groups.keys())}')
        for name, file in groups.items():
            if name in loaded.groups:
                got = np.asarray(loaded.groups[name])
                case.check(f'groups[{name}]', got.dtype == np.uint32 and np.array_equal(got, load_array(case.base, file, '<u4')), f'{got.dtype} {got[:10]}')
        dpg = case.spec.get('dpg', {})
        case.check('dpg_groups', sorted(loaded.data_per_group.keys()) == sorted(dpg.keys()), f'{sorted(loaded.data_per_group.keys())}')
        for group, arrays in dpg.items():
            for name, spec in arrays.items():
                got = loaded.data_per_group.get(group, {}).get(name)
                case.check(f'dpg[{group}][{name}]_present', got is not None, 'missing')
                if got is not None:
                    compare_values(case, f'dpg[{group}][{name}]', got, spec)
    finally:
        loaded.close()


CHECKERS = {'trk': check_trk, 'tck': check_tck, 'trx': check_trx}


def main():
    path = sys.argv[1]
    base = os.path.dirname(os.path.abspath(path))
    with open(path) as f:
        cases = json.load(f)['cases']
    report = []
    ok = True
    for spec in cases:
        case = Case(spec, base)
        try:
            CHECKERS[spec['kind']](case)
        except Exception as error:  # a reader that refuses the file is a failure of that case
            case.failures.append(f'{type(error).__name__}: {error}')
        failed = len(case.failures) > 0
        if failed != bool(spec.get('expect_fail')):
            ok = False
        report.append({'name': spec['name'], 'checks': case.checks, 'failures': case.failures})
    versions = {'python': sys.version.split()[0], 'nibabel': nib.__version__, 'numpy': np.__version__, 'trx-python': getattr(trx, '__version__', 'unknown')}
    print(json.dumps({'cases': report, 'versions': versions}))
    sys.exit(0 if ok else 1)


if __name__ == '__main__':
    main()
