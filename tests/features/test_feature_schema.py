"""The feature table's contract: one grammar for column names, one class order, one check."""

import pytest

from rvfault.errors import ParameterError
from rvfault.features import schema
from rvfault.dynamics.defects.fault_classes import FAULT_CLASSES


def test_names_round_trip():
    for set_ in schema.FEATURE_SETS:
        name = schema.format_feature(set_, "acc_housing_1", "cycloid_mesh_h1_crank_-1__x")
        p = schema.parse_feature(name)
        # the feature part may itself hold the separator: only the first two split
        assert p == (set_, "acc_housing_1", "cycloid_mesh_h1_crank_-1__x")
        assert schema.format_feature(*p) == name


@pytest.mark.parametrize("name", ["run_id", "label", "odd_name", "xx__acc__rms", "ci__acc",
                                  "ci____rms", "ci__acc__"])
def test_what_is_not_a_feature(name):
    assert schema.parse_feature(name) is None


def test_bad_parts_are_refused():
    with pytest.raises(ParameterError, match="feature set"):
        schema.format_feature("bogus", "acc", "rms")
    with pytest.raises(ParameterError, match="channel"):
        schema.format_feature("ci", "a__b", "rms")
    with pytest.raises(ParameterError, match="--sets"):
        schema.check_sets(["ci", "nope"])
    with pytest.raises(ParameterError, match="--sets"):
        schema.check_sets([])


def test_select_feature_columns():
    cols = ["run_id", "ci__acc1__rms", "ci__enc__rms", "sb__acc1__ser", "spec__acc1__b000",
            "odd_name"]
    assert schema.select_feature_columns(cols, ["ci"]) == ["ci__acc1__rms", "ci__enc__rms"]
    assert schema.select_feature_columns(cols, ["ci", "sb"], ["acc1"]) == ["ci__acc1__rms",
                                                                           "sb__acc1__ser"]
    assert schema.feature_sets_of(cols) == ["ci", "sb", "spec"]


def test_class_order_is_the_fault_catalogue():
    assert schema.CLASS_ORDER == tuple(FAULT_CLASSES)
    assert schema.HEALTHY == schema.CLASS_ORDER[0] == "healthy"
    assert schema.class_order(["zz", "carrier_hole", "healthy"]) == ["healthy", "carrier_hole",
                                                                     "zz"]


def test_the_learn_modules_hold_no_copy_of_the_contract():
    # the contract is defined once: the learn modules import it (same objects), none redefines
    from rvfault.learn import classifiers, evaluate, splits

    assert classifiers.FEATURE_SETS is schema.FEATURE_SETS
    assert splits.class_order is schema.class_order
    assert evaluate.validate_table is schema.validate_table
    for m in (classifiers, evaluate, splits):
        assert "META_COLUMNS" not in vars(m) or vars(m)["META_COLUMNS"] is schema.META_COLUMNS
        assert "CLASS_ORDER" not in vars(m)
