"""The paper's values of the tasks it reports (Table I of both set-ups, as the text names them,
ERRATA item 10; Table II), as ``(mean, std)``: a scenario's ``paper`` names its row, and a
campaign's ``table.md`` shows it beside ours. The paper reports velocities as magnitudes."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperValues:
    """One task's row; each field is named after the trial record's field it stands beside."""

    table: str  # where the paper reports it
    initial_position: str | None = None  # the start box, as the paper prints it
    surface_offset: tuple[float, float] | None = None  # m
    contact_error: tuple[float, float] | None = None  # m
    leave_error: tuple[float, float] | None = None  # m
    stop_error: tuple[float, float] | None = None  # m
    pre_contact_velocity: tuple[float, float] | None = None  # m/s
    pre_transition_velocity: tuple[float, float] | None = None  # m/s
    stable_contacts: str = "30/30"


PAPER = {
    "table1_setup1_scenario1": PaperValues(
        table="Table I, set-up 1, Scenario 1",
        initial_position="[-0.5 +- 0.2, 0.0 +- 0.4, 0.8 +- 0.1]",
        contact_error=(0.0, 0.03),
        leave_error=(0.0, 0.01),
        pre_contact_velocity=(0.008, 0.006),
        pre_transition_velocity=(0.24, 0.14),
    ),
    "table1_setup1_scenario2": PaperValues(
        table="Table I, set-up 1, Scenario 2",
        initial_position="[-0.5 +- 0.1, 0.0 +- 0.3, 0.8 +- 0.1]",
        contact_error=(0.0, 2e-3),
        stop_error=(0.0, 4e-3),
        pre_contact_velocity=(0.007, 0.001),
        pre_transition_velocity=(0.25, 0.13),
    ),
    # The bumpy fender (ERRATA item 10). Its pre-contact velocity is printed "0.006 +- 0.00".
    "table1_setup2_scenario1": PaperValues(
        table="Table I, set-up 2, Scenario 1",
        initial_position="[-0.5 +- 0.1, -0.2 +- 0.3, 0.8 +- 0.2]",
        contact_error=(0.0, 0.02),
        leave_error=(0.0, 6e-3),
        pre_contact_velocity=(0.006, 0.0),
        pre_transition_velocity=(0.29, 0.02),
    ),
    # Its contact error is printed "0.0 +- x 10^-3", the mantissa lost: left out.
    "table1_setup2_scenario2": PaperValues(
        table="Table I, set-up 2, Scenario 2",
        initial_position="[-0.5 +- 0.1, -0.0 +- 0.3, 0.8 +- 0.2]",
        stop_error=(0.0, 2e-3),
        pre_contact_velocity=(0.006, 0.0),
        pre_transition_velocity=(0.27, 0.04),
    ),
    "table2": PaperValues(
        table="Table II",
        initial_position="[-0.5 +- 0.1, -0.1 +- 0.3, 0.8 +- 0.2]",
        surface_offset=(0.06, 0.04),
        contact_error=(0.0764, 0.13),
        pre_contact_velocity=(0.006, 0.005),
        pre_transition_velocity=(0.13, 0.013),
    ),
}
