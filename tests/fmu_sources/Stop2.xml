<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Stop2" guid="{0b7c3a52-9d2e-4f61-8a0e-6c1f3b2d7e02}"
  description="y = time; the FMU ends the run (fmi2Discard, fmi2Terminated) once time passes t_stop"
  generationTool="tests/fmu_builders.py" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Stop2" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.05"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="0.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="t_stop" valueReference="1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.35" unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
