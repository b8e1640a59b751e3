<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="QualityRail" guid="{2fade217-8405-fd76-c5c2-02c65cb973c8}" description="QUALITYRAIL (quadratic-to-linear) longitudinal force model of a pneumatic road tyre on a steel rail, for road-rail vehicles" version="0.1.0" generationTool="fmu-build 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="QualityRail" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001" offset="0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="km/h" factor="3.6" offset="0"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Calls of the FMI functions and state changes"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="slip" valueReference="1" description="Longitudinal slip s = (omega*R - V)/|V| (1), ISO 8855: negative when braking, -1 = locked wheel; |s| &gt; 100 acts as +-100" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="load" valueReference="2" description="Vertical wheel load (N); below 1 mN (also &lt;= 0) the wheel is lifted off and gives zero force; above 1e6 N it acts as 1e6 N" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" start="25500"/>
    </ScalarVariable>
    <ScalarVariable name="speed" valueReference="3" description="Travel speed V (m/s); the surfaces use |V|; beyond +-100 m/s it acts as +-100 m/s" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="km/h" start="2.3333"/>
    </ScalarVariable>
    <ScalarVariable name="wetness" valueReference="4" description="Rail wetness (1): 0 dry, 1 wet, linear blend of the dry and wet defining points" causality="input" variability="continuous">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="wheel_speed" valueReference="5" description="Wheel angular speed omega (rad/s), positive rolling forwards; used when slip_source = 1 (kinematic), ignored otherwise" causality="input" variability="continuous">
      <Real unit="rad/s" start="4.761836734693878"/>
    </ScalarVariable>
    <ScalarVariable name="force" valueReference="10" description="Longitudinal tyre force (N), positive forward (negative when braking)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="11" description="Friction coefficient force/load (1); 0 when the wheel is lifted (load below 1 mN)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="slip_stiffness" valueReference="12" description="Steady-state slip stiffness dF/ds at the current slip (N per unit slip)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="13" description="Current peak slip x1 of point B (1)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="y1" valueReference="14" description="Current peak friction coefficient y1 of point B (1)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="y2" valueReference="15" description="Current locked-wheel friction coefficient y2 of point C (1)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="x0" valueReference="16" description="Current tangent slip x0 of point D, where the parabola meets the straight line (1)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="slip_used" valueReference="17" description="Slip the curve used (1): the slip input (slip_source = 0) or the transient kinematic slip u/sigma + low-speed damping (slip_source = 1)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="wheel_torque" valueReference="18" description="Torque of the tyre force on the wheel about its axle (N.m), positive in the sense of positive wheel_speed: -force*rolling_radius (a driving force brakes the wheel)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="slip_source" valueReference="20" description="Slip source (0 or 1): 0 = the slip input (default); 1 = kinematic: the transient slip from wheel_speed, speed and rolling_radius, well defined through standstill" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="rolling_radius" valueReference="21" description="Rolling radius R (m, &gt; 0) of the kinematic mode: slip velocity omega*R - V" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.49" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="slip_relaxation_length" valueReference="22" description="Relaxation length sigma (m, &gt;= 0) of the kinematic mode's transient slip: sigma ds/dt + |V| s = omega*R - V; 0 = the kinematic slip (omega*R - V)/max(|V|, 0.3 m/s) without a state" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.15" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.load_N" valueReference="100" description="reference vertical load of the factors" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="25500" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="reference.speed_mps" valueReference="101" description="reference speed of the factors" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="km/h" start="2.3333" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="validity.load_min_N" valueReference="102" description="lowest load of the surfaces (clamped below)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="15000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="validity.load_max_N" valueReference="103" description="highest load of the surfaces (clamped above)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" start="35000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="validity.speed_min_mps" valueReference="104" description="lowest speed |V| of the surfaces (clamped below)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="km/h" start="0.5" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="validity.speed_max_mps" valueReference="105" description="highest speed |V| of the surfaces (clamped above)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="km/h" start="5" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="dynamics.relaxation_length_m" valueReference="106" description="longitudinal relaxation length (0 = steady state)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="scaling.peak_friction" valueReference="107" description="scaling factor of the peak friction coefficient y1" causality="parameter" variability="tunable" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="scaling.locked_friction" valueReference="108" description="scaling factor of the locked-wheel friction coefficient y2" causality="parameter" variability="tunable" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="scaling.peak_slip" valueReference="109" description="scaling factor of the peak slip x1" causality="parameter" variability="tunable" initial="exact">
      <Real start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.x1.at_reference" valueReference="110" description="dry peak slip x1 at the reference load and speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.15" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="dry.x1.load_c1" valueReference="111" description="dry peak slip x1: load factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="dry.x1.load_c2" valueReference="112" description="dry peak slip x1: load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.x1.speed_c1" valueReference="113" description="dry peak slip x1: speed factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.x1.speed_c2" valueReference="114" description="dry peak slip x1: speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y1.at_reference" valueReference="115" description="dry peak friction coefficient y1 at the reference load and speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.6" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y1.load_c1" valueReference="116" description="dry peak friction coefficient y1: load factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.06"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y1.load_c2" valueReference="117" description="dry peak friction coefficient y1: load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y1.speed_c1" valueReference="118" description="dry peak friction coefficient y1: speed factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.02"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y1.speed_c2" valueReference="119" description="dry peak friction coefficient y1: speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y2.at_reference" valueReference="120" description="dry locked-wheel friction coefficient y2 at the reference load and speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.65" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y2.load_c1" valueReference="121" description="dry locked-wheel friction coefficient y2: load factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y2.load_c2" valueReference="122" description="dry locked-wheel friction coefficient y2: load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y2.speed_c1" valueReference="123" description="dry locked-wheel friction coefficient y2: speed factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.03"/>
    </ScalarVariable>
    <ScalarVariable name="dry.y2.speed_c2" valueReference="124" description="dry locked-wheel friction coefficient y2: speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.x1.at_reference" valueReference="125" description="wet peak slip x1 at the reference load and speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.12" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="wet.x1.load_c1" valueReference="126" description="wet peak slip x1: load factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="wet.x1.load_c2" valueReference="127" description="wet peak slip x1: load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.x1.speed_c1" valueReference="128" description="wet peak slip x1: speed factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.x1.speed_c2" valueReference="129" description="wet peak slip x1: speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y1.at_reference" valueReference="130" description="wet peak friction coefficient y1 at the reference load and speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y1.load_c1" valueReference="131" description="wet peak friction coefficient y1: load factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.06"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y1.load_c2" valueReference="132" description="wet peak friction coefficient y1: load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y1.speed_c1" valueReference="133" description="wet peak friction coefficient y1: speed factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y1.speed_c2" valueReference="134" description="wet peak friction coefficient y1: speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y2.at_reference" valueReference="135" description="wet locked-wheel friction coefficient y2 at the reference load and speed" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y2.load_c1" valueReference="136" description="wet locked-wheel friction coefficient y2: load factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.05"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y2.load_c2" valueReference="137" description="wet locked-wheel friction coefficient y2: load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y2.speed_c1" valueReference="138" description="wet locked-wheel friction coefficient y2: speed factor, linear coefficient c1" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.15"/>
    </ScalarVariable>
    <ScalarVariable name="wet.y2.speed_c2" valueReference="139" description="wet locked-wheel friction coefficient y2: speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.rolling_resistance.coefficient" valueReference="140" description="rolling resistance: drag per unit load c0 (0 = off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.rolling_resistance.speed_coefficient_spm" valueReference="141" description="rolling resistance: extra drag per unit load and m/s c1 (s/m)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.relaxation_lag.length_m" valueReference="142" description="relaxation lag of the slip seen by the curve: relaxation length (0 = off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.judder.amplitude" valueReference="143" description="judder: force oscillation amplitude per unit load past the peak on a dry rail (0 = off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.judder.frequency_hz" valueReference="144" description="judder: oscillation frequency (Hz)" causality="parameter" variability="fixed" initial="exact">
      <Real start="20" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.judder.onset_slip" valueReference="145" description="judder: slip past the peak over which the amplitude grows to full" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.thermal.sensitivity_per_mj" valueReference="146" description="thermal: friction x (1 - S x/(S + x)) with x = k W for k &gt;= 0, x (1 + S x/(S + x)) with x = |k| W for k &lt; 0 (friction rising); k per MJ of stored sliding work W (0 = off), S the saturation (1: 1/(1 + k W))" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.thermal.cooling_time_s" valueReference="147" description="thermal: cooling time constant of the stored sliding work (s)" causality="parameter" variability="fixed" initial="exact">
      <Real start="60" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.sliding_velocity.drop_dry" valueReference="148" description="sliding velocity: largest relative friction drop past the peak, dry rail (0 = off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.sliding_velocity.drop_wet" valueReference="149" description="sliding velocity: largest relative friction drop past the peak, wet rail (0 = off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.sliding_velocity.velocity_mps" valueReference="150" description="sliding velocity: sliding-speed scale of the drop" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="km/h" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="effects.asymmetry.peak_slip" valueReference="151" description="asymmetry: relative change of the driving peak slip x1 (0 = symmetric)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="-1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.asymmetry.peak_friction" valueReference="152" description="asymmetry: relative change of the driving peak friction y1 (0 = symmetric)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="-1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.asymmetry.locked_friction" valueReference="153" description="asymmetry: relative change of the driving locked friction y2 (0 = symmetric)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="-1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.thermal.saturation" valueReference="154" description="thermal: saturation S, the largest relative change of the friction, in (0, 1] (1 = friction x 1/(1 + k W))" causality="parameter" variability="fixed" initial="exact">
      <Real start="1" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.relaxation_lag.damping" valueReference="155" description="relaxation lag: tread damping c, force c (2 y1/x1) Fz (s - s_lagged) beside the curve at the lagged slip, c a fraction of the initial slip stiffness (0 = none)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="effects.judder.wet_factor" valueReference="156" description="judder: amplitude on a wet rail as a multiple of the dry one, in [0, 4] (0 = dry rail only)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0" min="0" max="4"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="1 2 3 4 5" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 3 4 5" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 3 4 5" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="2 3 4" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="10" dependencies="2 3 4" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="11" dependencies="2 3 4" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="12" dependencies="2 3 4" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="13" dependencies="1 3 5" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="14" dependencies="1 2 3 4 5" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
