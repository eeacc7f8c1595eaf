import dataclasses
import math

import numpy as np
import pytest

from tlfm import TABLE2, TLFMParameters


def test_paper_reads_table2_as_documented():
    p = TLFMParameters.paper()
    # EI from the static tip stiffness of a cantilever seen as a root rotation:
    # tip force F, tip deflection w = F L^3 / (3 EI), root torque F L,
    # angle w / L  ->  Ks = F L / (w / L) = 3 EI / L.
    for Ks, L, EI in ((22.0, 0.201, p.EI1), (2.5, 0.201, p.EI2)):
        F = 1.0
        w = F * L ** 3 / (3 * EI)
        assert F * L / (w / L) == pytest.approx(Ks, rel=1e-12)
    assert (p.Jh1, p.Jh2) == (TABLE2["Jeq1"], TABLE2["Jeq2"])
    assert (p.mh2, p.Jp, p.Mp) == (0.0, 0.0, 0.145)
    assert 0 < p.zeta < 0.05
    assert (p.Beq1, p.Beq2) == (4.0, 1.5)


def test_link_masses_and_lengths_agree_with_table2_arm_inertias():
    # Jarm_i = m_i L_i^2 / 3 for a uniform rod about its end: link 1 agrees
    # within 1.1 %, link 2 within 0.02 %.
    for i, tol in ((1, 0.011), (2, 2e-4)):
        m, L = TABLE2[f"m{i}"], TABLE2[f"L{i}"]
        assert m * L ** 2 / 3 == pytest.approx(TABLE2[f"Jarm{i}"], rel=tol)


def test_payload_option_and_replace():
    p = TLFMParameters.paper(payload=0.3)
    assert p.Mp == 0.3
    q = dataclasses.replace(p, EI2=0.2)
    assert q.EI2 == 0.2 and q.Mp == 0.3 and p.EI2 != 0.2
    assert p.replace(Mp=0.1).Mp == 0.1


def test_as_dict_round_trip():
    p = TLFMParameters.paper().replace(Jp=1e-4)
    d = p.as_dict()
    assert list(d) == list(TLFMParameters.field_names())
    assert all(isinstance(v, float) for v in d.values())
    assert TLFMParameters.from_dict(d) == p
    # Other blocks' params (in an interconnect) are ignored only when named.
    assert TLFMParameters.from_dict({**d, "c1": 3.0}, ignore=("c1",)) == p
    with pytest.raises(ValueError, match="unknown parameter 'c1'"):
        TLFMParameters.from_dict({**d, "c1": 3.0})
    assert TLFMParameters.from_dict({"Mp": 0.2}, base=p).Mp == 0.2


def test_frozen():
    p = TLFMParameters.paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.Mp = 1.0


POSITIVE = ["L1", "L2", "m1", "m2", "EI1", "EI2", "Kg1", "Kg2", "Rm1", "Rm2",
            "coulomb_speed", "gauge_gain1", "gauge_gain2"]
NONNEGATIVE = ["Jh1", "Jh2", "mh2", "Mp", "Jp", "Beq1", "Beq2", "Km1", "Km2",
               "Kt1", "Kt2", "Jt1", "Jr2", "coulomb1", "coulomb2", "current_lag1",
               "current_lag2", "stiction1", "stiction2", "stribeck_speed1",
               "stribeck_speed2"]
EFFICIENCY = ["eta_g1", "eta_g2", "eta_m1", "eta_m2"]
SIGNED = ["gauge_slope1", "gauge_slope2", "torque_bias1", "torque_bias2"]


def test_every_field_is_validated():
    covered = (set(POSITIVE) | set(NONNEGATIVE) | set(EFFICIENCY) | set(SIGNED)
               | {"zeta", "zeta1", "zeta2", "coulomb_skew1", "coulomb_skew2"})
    assert covered == set(TLFMParameters.field_names())


@pytest.mark.parametrize("name", ["zeta1", "zeta2"])
@pytest.mark.parametrize("value", [-0.5, 1.0, 1.5])
def test_link_damping_ratios_are_in_range_or_the_sentinel(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        TLFMParameters(**{name: value})


@pytest.mark.parametrize("name", ["coulomb_skew1", "coulomb_skew2"])
@pytest.mark.parametrize("value, accepted", [(-1.0, True), (1.0, True), (0.3, True),
                                             (-1.5, False), (1.0001, False)])
def test_friction_asymmetries_are_within_minus_one_and_one(name, value, accepted):
    if accepted:
        assert getattr(TLFMParameters(**{name: value}), name) == value
    else:
        with pytest.raises(ValueError, match=rf"^{name} must be [<>]= -?1.0, got {value}"):
            TLFMParameters(**{name: value})


@pytest.mark.parametrize("name", TLFMParameters.field_names())
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_fields_raise_naming_the_field(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be finite"):
        TLFMParameters(**{name: value})


@pytest.mark.parametrize("name", POSITIVE)
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_positive_fields(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be > 0, got {value}"):
        TLFMParameters(**{name: value})


@pytest.mark.parametrize("name", NONNEGATIVE)
def test_nonnegative_fields(name):
    assert getattr(TLFMParameters(**{name: 0.0}), name) == 0.0
    with pytest.raises(ValueError, match=rf"^{name} must be >= 0, got -0.5"):
        TLFMParameters(**{name: -0.5})


@pytest.mark.parametrize("name", EFFICIENCY)
@pytest.mark.parametrize("value", [0.0, 1.2])
def test_efficiencies(name, value):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        TLFMParameters(**{name: value})


@pytest.mark.parametrize("value", [-0.01, 1.0, 2.0])
def test_zeta_range(value):
    with pytest.raises(ValueError, match=r"^zeta must be"):
        TLFMParameters(zeta=value)
    assert TLFMParameters(zeta=0.0).zeta == 0.0


@pytest.mark.parametrize("value", ["0.2", None, True, [0.2]])
def test_non_numbers_raise_type_error(value):
    with pytest.raises(TypeError, match=r"^Mp must be a real number"):
        TLFMParameters(Mp=value)


def test_numpy_scalars_are_accepted_as_floats():
    p = TLFMParameters(Mp=np.float32(0.25), L1=np.int64(1))
    assert type(p.Mp) is float and p.L1 == 1.0


def test_joint_friction_fields_are_the_model_fields_that_act_at_a_joint():
    # The fields' own descriptions (FIELD_INFO) name the joint they act at;
    # JOINT_FRICTION_FIELDS must be exactly those of the arm's model, a pair
    # per law (one per joint), none of them the drives' or the instruments'.
    import re

    from tlfm.parameters import (DRIVE_FIELDS, FIELD_INFO, JOINT_FRICTION_FIELDS,
                                 MODEL_FIELDS, RIG_FIELDS)

    at_a_joint = {f for f in MODEL_FIELDS if re.search(r"\bjoint [12]\b", FIELD_INFO[f][1])}
    assert set(JOINT_FRICTION_FIELDS) == at_a_joint
    assert len(set(JOINT_FRICTION_FIELDS)) == len(JOINT_FRICTION_FIELDS)
    assert not set(JOINT_FRICTION_FIELDS) & (set(DRIVE_FIELDS) | set(RIG_FIELDS))
    for first, second in zip(JOINT_FRICTION_FIELDS[::2], JOINT_FRICTION_FIELDS[1::2]):
        assert (first[-1], second[-1]) == ("1", "2") and first[:-1] == second[:-1]
