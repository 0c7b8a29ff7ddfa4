"""Validation of the fault injector's configuration: each error names its field."""

from __future__ import annotations

import re

import pytest

from sim_bridge.faults import LinkFaultProxy, LinkFaults, ProxyConfig, faults_per_direction

LOOP = ("127.0.0.1", 0)


@pytest.mark.parametrize(("kwargs", "field"), [
    (dict(loss=-0.01), "loss"),
    (dict(loss=1.01), "loss"),
    (dict(duplicate=float("nan")), "duplicate"),
    (dict(reorder="0.1"), "reorder"),
    (dict(corrupt=True), "corrupt"),
    (dict(delay_s=-1e-3), "delay_s"),
    (dict(jitter_s=float("inf")), "jitter_s"),
    (dict(reorder_hold_s=-1.0), "reorder_hold_s"),
    (dict(corrupt_bits=0), "corrupt_bits"),
    (dict(corrupt_bits=1.5), "corrupt_bits"),
    (dict(seed=-1), "seed"),
    (dict(blackouts=[(2.0, 1.0)]), "blackouts[0]"),
    (dict(blackouts=[(0.0, 1.0), (3.0,)]), "blackouts[1]"),
    (dict(blackouts=[(-1.0, 1.0)]), "blackouts[0].t_start"),
    (dict(blackouts="0:1"), "blackouts"),
])
def test_link_faults_reject_bad_values_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match="^" + re.escape(field) + ":"):
        LinkFaults(**kwargs)


def test_link_faults_normalise_and_describe():
    f = LinkFaults(blackouts=[[3, 4], (1, 2)])
    assert f.blackouts == ((1.0, 2.0), (3.0, 4.0))
    assert f.in_blackout(1.0) and not f.in_blackout(2.0) and f.in_blackout(3.5)
    assert LinkFaults().is_clean and not f.is_clean and not LinkFaults(delay_s=0.01).is_clean


def test_from_mapping_names_where_and_key():
    assert LinkFaults.from_mapping({"loss": 0.1, "delay_s": 0.02}) == LinkFaults(
        loss=0.1, delay_s=0.02)
    with pytest.raises(ValueError, match=r"^faults\.uplink\.los: unknown"):
        LinkFaults.from_mapping({"los": 0.1}, where="faults.uplink")
    with pytest.raises(ValueError, match=r"^faults\.loss: must be a probability"):
        LinkFaults.from_mapping({"loss": 2})
    with pytest.raises(ValueError, match=r"^faults: must be a mapping"):
        LinkFaults.from_mapping([0.1])


@pytest.mark.parametrize(("kwargs", "field"), [
    (dict(listen=("0.0.0.0", 14540)), "listen"),
    (dict(forward_bind=("0.0.0.0", 0)), "forward_bind"),
    (dict(listen=("127.0.0.1", 70000)), "listen"),
    (dict(forward="127.0.0.1:14580"), "forward"),
    (dict(ground=("no-such-host.invalid", 1)), "ground"),
    (dict(uplink={"loss": 0.1}), "uplink"),
    (dict(max_queue=0), "max_queue"),
    (dict(read_batch=0), "read_batch"),
    (dict(poll_s=0.0), "poll_s"),
    (dict(allow_remote="yes"), "allow_remote"),
])
def test_proxy_config_rejects_bad_values_naming_the_field(kwargs, field):
    base = dict(listen=LOOP, forward=("127.0.0.1", 14580))
    base.update(kwargs)
    with pytest.raises(ValueError, match=rf"^{field}:"):
        ProxyConfig(**base)


def test_nothing_binds_beyond_loopback_unless_asked():
    cfg = ProxyConfig(listen=("localhost", 0), forward=("127.0.0.1", 14580))
    assert cfg.listen == ("127.0.0.1", 0)
    with LinkFaultProxy(cfg) as proxy:
        assert proxy.listen_address[0] == "127.0.0.1"
        assert proxy.vehicle_side_address[0] == "127.0.0.1"
    remote = ProxyConfig(listen=("0.0.0.0", 0), forward=("127.0.0.1", 14580), allow_remote=True)
    assert remote.listen == ("0.0.0.0", 0)


def test_faults_per_direction_shares_and_overrides():
    up, down = faults_per_direction({"loss": 0.1, "seed": 3, "downlink": {"delay_s": 0.02}})
    assert up == LinkFaults(loss=0.1, seed=3)
    assert down == LinkFaults(loss=0.1, seed=3, delay_s=0.02)
    with pytest.raises(ValueError, match=r"^faults\.downlink\.delay: unknown"):
        faults_per_direction({"downlink": {"delay": 0.02}})
    with pytest.raises(ValueError, match=r"^mission\.faults\.jitter_s: must be"):
        faults_per_direction({"jitter_s": -1}, where="mission.faults")
    with pytest.raises(ValueError, match=r"^faults\.uplink: must be a mapping"):
        faults_per_direction({"uplink": 0.1})


def test_pump_rejects_a_non_finite_time():
    with LinkFaultProxy(ProxyConfig(listen=LOOP, forward=("127.0.0.1", 14580))) as proxy:
        with pytest.raises(ValueError, match=r"^now:"):
            proxy.pump(float("nan"))
