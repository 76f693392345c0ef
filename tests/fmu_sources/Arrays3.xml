<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Arrays3"
  instantiationToken="{3c1d8e6a-2f4b-4a7e-9c5d-8b0e1f2a3d04}"
  description="der(x[i]) = -k[i] x[i] + u[i] over arrays of 3; a Binary and a Clock variable"
  generationTool="tests/fmu_builders.py" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Arrays3" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="Arrays3" canHandleVariableCommunicationStepSize="true"
    canReturnEarlyAfterIntermediateUpdate="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.05"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="k" valueReference="1" causality="parameter" variability="fixed" start="1 2 4" unit="1/s">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="u" valueReference="2" causality="input" start="0 0 0" unit="1/s">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="x" valueReference="3" causality="output" variability="continuous" initial="exact" start="1 1 1">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="der(x)" valueReference="4" causality="local" variability="continuous" derivative="3" unit="1/s">
      <Dimension start="3"/>
    </Float64>
    <Int32 name="interface" valueReference="5" causality="output" variability="discrete" initial="calculated"
      description="1: instantiated for Co-Simulation, 2: for Model Exchange"/>
    <Float64 name="t_stop" valueReference="6" causality="parameter" variability="fixed" start="1e30" unit="s"
      description="the FMU ends the run at this time"/>
    <Binary name="blob" valueReference="7" causality="output" variability="discrete" initial="exact">
      <Start value="0a0b"/>
    </Binary>
    <Clock name="tick" valueReference="8" causality="input" intervalVariability="triggered"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <ContinuousStateDerivative valueReference="4" dependencies="2 3"/>
    <InitialUnknown valueReference="4" dependencies="1 2 3"/>
    <InitialUnknown valueReference="5" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
