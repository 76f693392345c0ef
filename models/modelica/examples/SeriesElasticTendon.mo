// A user's tendon in Modelica: the six tendon drives of the biped with a series-elastic tendon
// whose spring has an exponential toe region (soft when barely stretched, stiffening to the
// linear stiffness at the end of the toe) and viscous damping; slack below zero stretch.
// The drive (motor, PWM driver, gearhead, stick) calls the functions of ../TendonMotor.mo, so
// this file is compiled together with it; only the tendon is new here.

function toeTension "Exponential toe, then linear, plus damping; never pushes"
  input Real stretch(unit="m");
  input Real stretchRate(unit="m/s");
  input Real stiffness(unit="N/m") "slope of the linear region";
  input Real toeStretch(unit="m") "stretch where the toe ends";
  input Real toeShape "curvature of the toe: the slope at zero stretch is stiffness*exp(-toeShape)";
  input Real damping(unit="N.s/m");
  output Real tension(unit="N");
protected
  Real spring;
algorithm
  spring := if stretch < toeStretch then stiffness*toeStretch/toeShape*(exp(toeShape*(stretch/toeStretch - 1.0)) - exp(-toeShape)) else stiffness*toeStretch/toeShape*(1.0 - exp(-toeShape)) + stiffness*(stretch - toeStretch);
  tension := if stretch <= 0.0 then 0.0 else max(spring + damping*stretchRate, 0.0);
end toeTension;

model SeriesElasticTendon "Six tendon drives of the biped with an exponential-toe series-elastic tendon (the drive as TendonMotor.mo)"
  parameter Real pwm_max_count(unit="1") = 255.0 "PWM full scale (counts)";
  parameter Real pwm_max_voltage(unit="V") = 8.5 "terminal voltage at full-scale PWM";
  parameter Real pwm_brake(unit="1") = 1.0 "driver at PWM off: 1 brake (winding shorted), 0 coast (open); pwm.decay_mode";
  parameter Real motor_terminal_resistance(unit="Ohm") = 10.0 "winding resistance";
  parameter Real motor_torque_constant(unit="N.m/A") = 0.0245 "torque constant (= back-EMF constant, V.s/rad)";
  parameter Real motor_rotor_inertia(unit="kg.m2") = 8.0e-8 "rotor inertia at the motor shaft";
  parameter Real motor_no_load_current(unit="A") = 0.02 "no-load current (the motor's Coulomb friction)";
  parameter Real motor_viscous_friction(unit="N.m.s/rad") = 1.0e-7 "viscous friction at the motor shaft";
  parameter Real motor_friction_velocity(unit="rad/s") = 10.0 "regularisation speed of the no-load friction, tanh(w/w_f)";
  parameter Real gearhead_ratio(unit="1") = 21.0 "gear reduction N";
  parameter Real gearhead_efficiency(unit="1") = 0.797148 "driving efficiency: output torque eta_f N tau_m";
  parameter Real gearhead_efficiency_back(unit="1") = 0.644333 "back-driven efficiency: the load overcomes N tau_m / eta_b";
  parameter Real gearhead_efficiency_switch_power(unit="W") = 1.0 "motor power over which the gain switches, tanh(P/P_s)";
  parameter Real gearhead_coulomb_torque(unit="N.m") = 0.0150943 "breakaway torque of the gearhead's stick at its output (0: no stick)";
  parameter Real gearhead_stick_stiffness(unit="N.m/rad") = 50.0 "bristle stiffness of the stick";
  parameter Real gearhead_stick_damping(unit="N.m.s/rad") = 0.025 "bristle damping of the stick";
  parameter Real routing_spool_radius(unit="m") = 0.008 "spool radius";
  parameter Real tendon_stiffness(unit="N/m") = 20000.0 "tendon stiffness";
  parameter Real tendon_damping(unit="N.s/m") = 20.0 "tendon damping";
  parameter Real tendon_slack(unit="m") = 0.0 "tendon slack: stretch = r_s theta - excursion - slack";
  parameter Real max_substep(unit="s") = 0.5*min(gearhead_ratio^2*motor_rotor_inertia/(1.0/gearhead_efficiency_back*gearhead_ratio^2*(motor_viscous_friction + motor_torque_constant*motor_no_load_current/motor_friction_velocity) + 1.0/gearhead_efficiency_back*gearhead_ratio^2*motor_torque_constant^2/motor_terminal_resistance + (gearhead_ratio*(motor_torque_constant*pwm_max_voltage/motor_terminal_resistance))^2*0.5*(1.0/gearhead_efficiency_back - gearhead_efficiency)/gearhead_efficiency_switch_power + tendon_damping*routing_spool_radius^2 + (if gearhead_coulomb_torque > 0.0 then gearhead_stick_damping else 0.0)), sqrt(gearhead_ratio^2*motor_rotor_inertia/max(tendon_stiffness*routing_spool_radius^2 + (if gearhead_coulomb_torque > 0.0 then gearhead_stick_stiffness else 0.0), 1e-300))) "half the fastest time constant: a stable fixed RK4 sub-step";
  parameter Real tendon_toe_stretch(unit="m") = 0.001 "stretch where the toe region ends";
  parameter Real tendon_toe_shape(unit="1") = 3.0 "toe curvature: slope at zero stretch is tendon_stiffness*exp(-tendon_toe_shape)";
  input Real pwm_l1(unit="1") "PWM of motor l1, 0..pwm_max_count (clipped)";
  input Real excursion_l1(unit="m") "tendon path excursion of motor l1";
  input Real excursion_rate_l1(unit="m/s") "excursion rate of motor l1";
  input Real pwm_l2(unit="1") "PWM of motor l2, 0..pwm_max_count (clipped)";
  input Real excursion_l2(unit="m") "tendon path excursion of motor l2";
  input Real excursion_rate_l2(unit="m/s") "excursion rate of motor l2";
  input Real pwm_l3(unit="1") "PWM of motor l3, 0..pwm_max_count (clipped)";
  input Real excursion_l3(unit="m") "tendon path excursion of motor l3";
  input Real excursion_rate_l3(unit="m/s") "excursion rate of motor l3";
  input Real pwm_r1(unit="1") "PWM of motor r1, 0..pwm_max_count (clipped)";
  input Real excursion_r1(unit="m") "tendon path excursion of motor r1";
  input Real excursion_rate_r1(unit="m/s") "excursion rate of motor r1";
  input Real pwm_r2(unit="1") "PWM of motor r2, 0..pwm_max_count (clipped)";
  input Real excursion_r2(unit="m") "tendon path excursion of motor r2";
  input Real excursion_rate_r2(unit="m/s") "excursion rate of motor r2";
  input Real pwm_r3(unit="1") "PWM of motor r3, 0..pwm_max_count (clipped)";
  input Real excursion_r3(unit="m") "tendon path excursion of motor r3";
  input Real excursion_rate_r3(unit="m/s") "excursion rate of motor r3";
  output Real tension_l1(unit="N") "tendon tension of motor l1";
  output Real current_l1(unit="A") "motor current of motor l1";
  output Real motor_speed_l1(unit="rad/s") "speed of motor l1 at the gearhead output";
  output Real tension_l2(unit="N") "tendon tension of motor l2";
  output Real current_l2(unit="A") "motor current of motor l2";
  output Real motor_speed_l2(unit="rad/s") "speed of motor l2 at the gearhead output";
  output Real tension_l3(unit="N") "tendon tension of motor l3";
  output Real current_l3(unit="A") "motor current of motor l3";
  output Real motor_speed_l3(unit="rad/s") "speed of motor l3 at the gearhead output";
  output Real tension_r1(unit="N") "tendon tension of motor r1";
  output Real current_r1(unit="A") "motor current of motor r1";
  output Real motor_speed_r1(unit="rad/s") "speed of motor r1 at the gearhead output";
  output Real tension_r2(unit="N") "tendon tension of motor r2";
  output Real current_r2(unit="A") "motor current of motor r2";
  output Real motor_speed_r2(unit="rad/s") "speed of motor r2 at the gearhead output";
  output Real tension_r3(unit="N") "tendon tension of motor r3";
  output Real current_r3(unit="A") "motor current of motor r3";
  output Real motor_speed_r3(unit="rad/s") "speed of motor r3 at the gearhead output";
  Real theta_l1(unit="rad", start=0.0) "spool angle of motor l1 at the gearhead output";
  Real omega_l1(unit="rad/s", start=0.0) "gearhead output speed of motor l1";
  Real anchor_l1(unit="rad", start=0.0) "anchor of the gearhead stick of motor l1";
  Real anchor_moved_l1(unit="rad") "anchor of motor l1 at the start of a fixed sub-step";
  Real motor_torque_l1(unit="N.m") "torque of motor l1 at the motor shaft, after its friction";
  Real theta_l2(unit="rad", start=0.0) "spool angle of motor l2 at the gearhead output";
  Real omega_l2(unit="rad/s", start=0.0) "gearhead output speed of motor l2";
  Real anchor_l2(unit="rad", start=0.0) "anchor of the gearhead stick of motor l2";
  Real anchor_moved_l2(unit="rad") "anchor of motor l2 at the start of a fixed sub-step";
  Real motor_torque_l2(unit="N.m") "torque of motor l2 at the motor shaft, after its friction";
  Real theta_l3(unit="rad", start=0.0) "spool angle of motor l3 at the gearhead output";
  Real omega_l3(unit="rad/s", start=0.0) "gearhead output speed of motor l3";
  Real anchor_l3(unit="rad", start=0.0) "anchor of the gearhead stick of motor l3";
  Real anchor_moved_l3(unit="rad") "anchor of motor l3 at the start of a fixed sub-step";
  Real motor_torque_l3(unit="N.m") "torque of motor l3 at the motor shaft, after its friction";
  Real theta_r1(unit="rad", start=0.0) "spool angle of motor r1 at the gearhead output";
  Real omega_r1(unit="rad/s", start=0.0) "gearhead output speed of motor r1";
  Real anchor_r1(unit="rad", start=0.0) "anchor of the gearhead stick of motor r1";
  Real anchor_moved_r1(unit="rad") "anchor of motor r1 at the start of a fixed sub-step";
  Real motor_torque_r1(unit="N.m") "torque of motor r1 at the motor shaft, after its friction";
  Real theta_r2(unit="rad", start=0.0) "spool angle of motor r2 at the gearhead output";
  Real omega_r2(unit="rad/s", start=0.0) "gearhead output speed of motor r2";
  Real anchor_r2(unit="rad", start=0.0) "anchor of the gearhead stick of motor r2";
  Real anchor_moved_r2(unit="rad") "anchor of motor r2 at the start of a fixed sub-step";
  Real motor_torque_r2(unit="N.m") "torque of motor r2 at the motor shaft, after its friction";
  Real theta_r3(unit="rad", start=0.0) "spool angle of motor r3 at the gearhead output";
  Real omega_r3(unit="rad/s", start=0.0) "gearhead output speed of motor r3";
  Real anchor_r3(unit="rad", start=0.0) "anchor of the gearhead stick of motor r3";
  Real anchor_moved_r3(unit="rad") "anchor of motor r3 at the start of a fixed sub-step";
  Real motor_torque_r3(unit="N.m") "torque of motor r3 at the motor shaft, after its friction";
initial equation
  // each tendon just taut at the first excursion, the stick unstressed
  theta_l1 = (excursion_l1 + tendon_slack)/routing_spool_radius;
  anchor_l1 = theta_l1;
  theta_l2 = (excursion_l2 + tendon_slack)/routing_spool_radius;
  anchor_l2 = theta_l2;
  theta_l3 = (excursion_l3 + tendon_slack)/routing_spool_radius;
  anchor_l3 = theta_l3;
  theta_r1 = (excursion_r1 + tendon_slack)/routing_spool_radius;
  anchor_r1 = theta_r1;
  theta_r2 = (excursion_r2 + tendon_slack)/routing_spool_radius;
  anchor_r2 = theta_r2;
  theta_r3 = (excursion_r3 + tendon_slack)/routing_spool_radius;
  anchor_r3 = theta_r3;
equation
  current_l1 = windingDrive(pwm_max_voltage*min(max(pwm_l1, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_l1))/motor_terminal_resistance;
  tension_l1 = toeTension(routing_spool_radius*theta_l1 - excursion_l1 - tendon_slack, routing_spool_radius*omega_l1 - excursion_rate_l1, tendon_stiffness, tendon_toe_stretch, tendon_toe_shape, tendon_damping);
  der(theta_l1) = omega_l1;
  motor_torque_l1 = motorTorque(current_l1, gearhead_ratio*omega_l1, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_l1) = (gearGain(motor_torque_l1, gearhead_ratio*omega_l1, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_l1 + stickTorque(theta_l1, omega_l1, anchor_l1, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_l1)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_l1) = anchorRate(theta_l1, omega_l1, anchor_l1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_l1 = movedAnchor(theta_l1, anchor_l1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_l1 = omega_l1;

  current_l2 = windingDrive(pwm_max_voltage*min(max(pwm_l2, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_l2))/motor_terminal_resistance;
  tension_l2 = toeTension(routing_spool_radius*theta_l2 - excursion_l2 - tendon_slack, routing_spool_radius*omega_l2 - excursion_rate_l2, tendon_stiffness, tendon_toe_stretch, tendon_toe_shape, tendon_damping);
  der(theta_l2) = omega_l2;
  motor_torque_l2 = motorTorque(current_l2, gearhead_ratio*omega_l2, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_l2) = (gearGain(motor_torque_l2, gearhead_ratio*omega_l2, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_l2 + stickTorque(theta_l2, omega_l2, anchor_l2, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_l2)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_l2) = anchorRate(theta_l2, omega_l2, anchor_l2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_l2 = movedAnchor(theta_l2, anchor_l2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_l2 = omega_l2;

  current_l3 = windingDrive(pwm_max_voltage*min(max(pwm_l3, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_l3))/motor_terminal_resistance;
  tension_l3 = toeTension(routing_spool_radius*theta_l3 - excursion_l3 - tendon_slack, routing_spool_radius*omega_l3 - excursion_rate_l3, tendon_stiffness, tendon_toe_stretch, tendon_toe_shape, tendon_damping);
  der(theta_l3) = omega_l3;
  motor_torque_l3 = motorTorque(current_l3, gearhead_ratio*omega_l3, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_l3) = (gearGain(motor_torque_l3, gearhead_ratio*omega_l3, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_l3 + stickTorque(theta_l3, omega_l3, anchor_l3, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_l3)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_l3) = anchorRate(theta_l3, omega_l3, anchor_l3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_l3 = movedAnchor(theta_l3, anchor_l3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_l3 = omega_l3;

  current_r1 = windingDrive(pwm_max_voltage*min(max(pwm_r1, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_r1))/motor_terminal_resistance;
  tension_r1 = toeTension(routing_spool_radius*theta_r1 - excursion_r1 - tendon_slack, routing_spool_radius*omega_r1 - excursion_rate_r1, tendon_stiffness, tendon_toe_stretch, tendon_toe_shape, tendon_damping);
  der(theta_r1) = omega_r1;
  motor_torque_r1 = motorTorque(current_r1, gearhead_ratio*omega_r1, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_r1) = (gearGain(motor_torque_r1, gearhead_ratio*omega_r1, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_r1 + stickTorque(theta_r1, omega_r1, anchor_r1, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_r1)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_r1) = anchorRate(theta_r1, omega_r1, anchor_r1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_r1 = movedAnchor(theta_r1, anchor_r1, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_r1 = omega_r1;

  current_r2 = windingDrive(pwm_max_voltage*min(max(pwm_r2, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_r2))/motor_terminal_resistance;
  tension_r2 = toeTension(routing_spool_radius*theta_r2 - excursion_r2 - tendon_slack, routing_spool_radius*omega_r2 - excursion_rate_r2, tendon_stiffness, tendon_toe_stretch, tendon_toe_shape, tendon_damping);
  der(theta_r2) = omega_r2;
  motor_torque_r2 = motorTorque(current_r2, gearhead_ratio*omega_r2, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_r2) = (gearGain(motor_torque_r2, gearhead_ratio*omega_r2, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_r2 + stickTorque(theta_r2, omega_r2, anchor_r2, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_r2)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_r2) = anchorRate(theta_r2, omega_r2, anchor_r2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_r2 = movedAnchor(theta_r2, anchor_r2, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_r2 = omega_r2;

  current_r3 = windingDrive(pwm_max_voltage*min(max(pwm_r3, 0.0), pwm_max_count)/pwm_max_count, pwm_max_voltage, pwm_brake, motor_torque_constant*(gearhead_ratio*omega_r3))/motor_terminal_resistance;
  tension_r3 = toeTension(routing_spool_radius*theta_r3 - excursion_r3 - tendon_slack, routing_spool_radius*omega_r3 - excursion_rate_r3, tendon_stiffness, tendon_toe_stretch, tendon_toe_shape, tendon_damping);
  der(theta_r3) = omega_r3;
  motor_torque_r3 = motorTorque(current_r3, gearhead_ratio*omega_r3, motor_torque_constant, motor_no_load_current, motor_viscous_friction, motor_friction_velocity);
  der(omega_r3) = (gearGain(motor_torque_r3, gearhead_ratio*omega_r3, gearhead_efficiency, gearhead_efficiency_back, gearhead_efficiency_switch_power)*gearhead_ratio*motor_torque_r3 + stickTorque(theta_r3, omega_r3, anchor_r3, gearhead_coulomb_torque, gearhead_stick_stiffness, gearhead_stick_damping) - routing_spool_radius*tension_r3)/(gearhead_ratio*gearhead_ratio*motor_rotor_inertia);
  der(anchor_r3) = anchorRate(theta_r3, omega_r3, anchor_r3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  anchor_moved_r3 = movedAnchor(theta_r3, anchor_r3, gearhead_coulomb_torque, gearhead_stick_stiffness);
  motor_speed_r3 = omega_r3;
  annotation(__tendon_cosim(
    input_rates(excursion_l1 = "excursion_rate_l1", excursion_l2 = "excursion_rate_l2", excursion_l3 = "excursion_rate_l3", excursion_r1 = "excursion_rate_r1", excursion_r2 = "excursion_rate_r2", excursion_r3 = "excursion_rate_r3"),
    substep_update(anchor_l1 = "anchor_moved_l1", anchor_l2 = "anchor_moved_l2", anchor_l3 = "anchor_moved_l3", anchor_r1 = "anchor_moved_r1", anchor_r2 = "anchor_moved_r2", anchor_r3 = "anchor_moved_r3"),
    max_substep = max_substep));
end SeriesElasticTendon;
