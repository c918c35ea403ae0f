<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ChargedGasKinetic" guid="{f448af27-ac08-409d-a281-16d1a5085e31}" description="Reduced kinetic model of a charged, aggregating granular gas (Singh &amp; Mazza, Eqs. 5-8): n, T, &lt;dq^2&gt;, B, d" author="the chargedgas developers" version="0.1.0" copyright="Copyright 2026 the chargedgas developers" license="MIT OR Apache-2.0" generationTool="chargedgas 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ChargedGasKinetic" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="ChargedGasKinetic" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/><DisplayUnit name="µm" factor="1000000"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/><DisplayUnit name="ms" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="1/m3"><BaseUnit m="-3"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="C"><BaseUnit s="1" A="1"/></Unit>
    <Unit name="C2"><BaseUnit s="2" A="2"/></Unit>
    <Unit name="W/kg"><BaseUnit m="2" s="-3"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1/(m3.s)"><BaseUnit m="-3" s="-1"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="W/m3"><BaseUnit kg="1" m="-1" s="-3"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="VolumeFraction" description="Fraction of the volume filled by monomers"><Real quantity="VolumeFraction" unit="1"/></SimpleType>
    <SimpleType name="CoulombStrength" description="Dimensionless Coulomb strength k_e q_ref^2/(m0 v_ref^2 d0)"><Real quantity="CoulombStrength" unit="1"/></SimpleType>
    <SimpleType name="ContactStrength" description="Dimensionless strength of the Hertz contact (elastic or dissipative)"><Real quantity="ContactStrength" unit="1"/></SimpleType>
    <SimpleType name="ChargeExchangeCoefficient" description="Charge exchanged per collision in q_ref per v_ref^eta"><Real quantity="ChargeExchangeCoefficient" unit="1"/></SimpleType>
    <SimpleType name="Exponent" description="A power-law exponent"><Real quantity="Exponent" unit="1"/></SimpleType>
    <SimpleType name="ReducedTemperature" description="Granular temperature in units of m0 v_ref^2"><Real quantity="ReducedTemperature" unit="1"/></SimpleType>
    <SimpleType name="Length" description="Length (SI)"><Real quantity="Length" unit="m"/></SimpleType>
    <SimpleType name="Mass" description="Mass (SI)"><Real quantity="Mass" unit="kg"/></SimpleType>
    <SimpleType name="Velocity" description="Velocity (SI)"><Real quantity="Velocity" unit="m/s"/></SimpleType>
    <SimpleType name="RelativeTolerance" description="Relative error tolerance of an integrator"><Real quantity="RelativeTolerance" unit="1"/></SimpleType>
    <SimpleType name="RestitutionCoefficient" description="Coefficient of the series restitution law e = 1 - C_eps g^(1/5)"><Real quantity="RestitutionCoefficient" unit="1"/></SimpleType>
    <SimpleType name="ElectricCharge" description="Charge (SI)"><Real quantity="ElectricCharge" unit="C"/></SimpleType>
    <SimpleType name="Time" description="Time (SI)"><Real quantity="Time" unit="s"/></SimpleType>
    <SimpleType name="NumberDensity" description="Number per volume (SI)"><Real quantity="NumberDensity" unit="1/m3"/></SimpleType>
    <SimpleType name="Energy" description="Energy (SI); the granular temperature is an energy"><Real quantity="Energy" unit="J"/></SimpleType>
    <SimpleType name="ElectricChargeVariance" description="Variance of a charge (SI)"><Real quantity="ElectricChargeVariance" unit="C2"/></SimpleType>
    <SimpleType name="BjerrumNumber" description="Ratio of the Coulomb energy of two aggregates at contact to their thermal energy"><Real quantity="BjerrumNumber" unit="1"/></SimpleType>
    <SimpleType name="ReducedTime" description="Time in units of t_ref = d0/v_ref"><Real quantity="ReducedTime" unit="1"/></SimpleType>
    <SimpleType name="ReducedNumberDensity" description="Number density in units of 1/d0^3"><Real quantity="ReducedNumberDensity" unit="1"/></SimpleType>
    <SimpleType name="ReducedChargeVariance" description="Charge variance in units of q_ref^2"><Real quantity="ReducedChargeVariance" unit="1"/></SimpleType>
    <SimpleType name="ReducedLength" description="Length in units of the monomer diameter d0"><Real quantity="ReducedLength" unit="1"/></SimpleType>
    <SimpleType name="ReducedMass" description="Mass in units of the monomer mass m0"><Real quantity="ReducedMass" unit="1"/></SimpleType>
    <SimpleType name="ReducedNumberDensityRate" description="Rate of change of n_star (1/d0^3) per second"><Real quantity="ReducedNumberDensityRate" unit="1/s"/></SimpleType>
    <SimpleType name="ReducedTemperatureRate" description="Rate of change of T_star (m0 v_ref^2) per second"><Real quantity="ReducedTemperatureRate" unit="1/s"/></SimpleType>
    <SimpleType name="ReducedChargeVarianceRate" description="Rate of change of dq2_star (q_ref^2) per second"><Real quantity="ReducedChargeVarianceRate" unit="1/s"/></SimpleType>
    <SimpleType name="SpecificPower" description="Power per unit mass (SI)"><Real quantity="SpecificPower" unit="W/kg"/></SimpleType>
    <SimpleType name="Rate" description="Rate per second (SI)"><Real quantity="Rate" unit="1/s"/></SimpleType>
    <SimpleType name="VolumeStrainRate" description="Relative rate of change of the volume, (dV/dt)/V (SI)"><Real quantity="VolumeStrainRate" unit="1/s"/></SimpleType>
    <SimpleType name="VolumetricRate" description="Events per volume and time (SI)"><Real quantity="VolumetricRate" unit="1/(m3.s)"/></SimpleType>
    <SimpleType name="MassDensity" description="Mass per volume (SI)"><Real quantity="MassDensity" unit="kg/m3"/></SimpleType>
    <SimpleType name="PowerDensity" description="Power per volume (SI)"><Real quantity="PowerDensity" unit="W/m3"/></SimpleType>
    <SimpleType name="Variant">
      <Enumeration>
        <Item name="integrals" value="1" description="Rates re-derived from the paper&apos;s appendix with its defects corrected (default)"/>
        <Item name="table" value="2" description="Table I as printed, g4 sign reversed; has the g5 pole at B = 1"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Restitution">
      <Enumeration>
        <Item name="auto" value="1" description="exact for integrals, series for table"/>
        <Item name="exact" value="2" description="Exact viscoelastic e(g) of the Hertz pair equation for E, D"/>
        <Item name="series" value="3" description="Leading series term e = 1 - C_eps g^(1/5), C_eps from E, D"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Enskog">
      <Enumeration>
        <Item name="auto" value="1" description="on for integrals, off for table"/>
        <Item name="on" value="2" description="Carnahan-Starling contact value chi(phi) on every collision rate"/>
        <Item name="off" value="3" description="dilute Boltzmann rates (chi = 1)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ContactDuration">
      <Enumeration>
        <Item name="auto" value="1" description="on for integrals, off for table"/>
        <Item name="on" value="2" description="Collision rates reduced by the soft contacts&apos; duration, 1/(1 + nu_E tau_c/2)"/>
        <Item name="off" value="3" description="instantaneous collisions"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Integrator">
      <Enumeration>
        <Item name="auto" value="1" description="DOP853 while not stiff, Rodas5P while stiff"/>
        <Item name="rodas5p" value="2" description="Rodas5P throughout (as before auto)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ObliqueContacts">
      <Enumeration>
        <Item name="auto" value="1" description="on for integrals with the exact law, off otherwise"/>
        <Item name="on" value="2" description="Restitutive loss with the centrifugal force of oblique impacts (they lose less)"/>
        <Item name="off" value="3" description="head-on restitution law e(g_n) at every impact angle"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Calls into the FMU and their arguments (debug logging)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors: the rejected call, the variable, its value and what is valid"/>
    <Category name="logStatusPending" description="Progress of long fmi2DoStep calls (a line every few seconds; on unless disabled)"/>
    <Category name="logAll" description="Everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="47.8" stepSize="0.0478"/>
  <ModelVariables>
    <ScalarVariable name="phi" valueReference="0" description="Monomer filling fraction" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="VolumeFraction" quantity="VolumeFraction" unit="1" min="1e-12" max="0.5" start="0.076"/>
    </ScalarVariable>
    <ScalarVariable name="K" valueReference="1" description="Coulomb strength K = k_e q_ref^2/(m0 v_ref^2 d0); 0 switches Coulomb off" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="CoulombStrength" quantity="CoulombStrength" unit="1" min="0" max="1000000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="E" valueReference="2" description="Elastic strength of the Hertz contact (reduced)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="ContactStrength" quantity="ContactStrength" unit="1" min="1e-6" max="1000000000000" start="278"/>
    </ScalarVariable>
    <ScalarVariable name="D" valueReference="3" description="Dissipative strength of the contact (reduced); 0 is elastic" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="ContactStrength" quantity="ContactStrength" unit="1" min="0" max="1000000000000" start="27.8"/>
    </ScalarVariable>
    <ScalarVariable name="C_dq" valueReference="4" description="Charge-exchange coefficient (q_ref per v_ref^eta)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="ChargeExchangeCoefficient" quantity="ChargeExchangeCoefficient" unit="1" min="0" max="1000000" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="eta" valueReference="5" description="Charge-exchange exponent: dq = C_dq |v.n|^eta" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Exponent" quantity="Exponent" unit="1" min="0" max="10" start="0.8"/>
    </ScalarVariable>
    <ScalarVariable name="T0_star" valueReference="6" description="Initial temperature in m0 v_ref^2 (1/3 means &lt;v^2&gt; = v_ref^2)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="ReducedTemperature" quantity="ReducedTemperature" unit="1" min="1e-6" max="1000000" start="0.3333333333333333"/>
    </ScalarVariable>
    <ScalarVariable name="d0" valueReference="7" description="Monomer diameter (length scale)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Length" quantity="Length" unit="m" min="1e-9" max="1000" start="0.00478"/>
    </ScalarVariable>
    <ScalarVariable name="m0" valueReference="8" description="Monomer mass (mass scale)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Mass" quantity="Mass" unit="kg" min="1e-27" max="1000000000" start="0.000152"/>
    </ScalarVariable>
    <ScalarVariable name="v_ref" valueReference="9" description="Reference velocity (velocity scale)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="Velocity" quantity="Velocity" unit="m/s" min="1e-9" max="100000000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="variant" valueReference="10" description="Rate functions: integrals (default) or table (the paper&apos;s Table I)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Variant" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="aggregation" valueReference="11" description="false: restitution only (n and d stay fixed)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="restitution" valueReference="12" description="Restitution law; exact is not available with variant = table" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Restitution" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="rtol" valueReference="13" description="Relative tolerance of the stiff integrator" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="RelativeTolerance" quantity="RelativeTolerance" unit="1" min="1e-14" max="0.1" start="1e-8"/>
    </ScalarVariable>
    <ScalarVariable name="C_eps" valueReference="14" description="Series restitution coefficient C_eps computed from E and D (never stale)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="RestitutionCoefficient" quantity="RestitutionCoefficient" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="q_ref" valueReference="15" description="Charge scale q_ref = sqrt(K m0 v_ref^2 d0 / k_e) (0 when K = 0)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="ElectricCharge" quantity="ElectricCharge" unit="C"/>
    </ScalarVariable>
    <ScalarVariable name="t_ref" valueReference="16" description="Time scale d0/v_ref" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real declaredType="Time" quantity="Time" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="17" description="Number density of aggregates" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="NumberDensity" quantity="NumberDensity" unit="1/m3"/>
    </ScalarVariable>
    <ScalarVariable name="T" valueReference="18" description="Granular temperature of aggregates" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Energy" quantity="Energy" unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="dq2" valueReference="19" description="Charge variance of aggregates &lt;dq^2&gt;" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ElectricChargeVariance" quantity="ElectricChargeVariance" unit="C2"/>
    </ScalarVariable>
    <ScalarVariable name="B" valueReference="20" description="Bjerrum number k_e &lt;dq^2&gt;/(T d)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="BjerrumNumber" quantity="BjerrumNumber" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="d" valueReference="21" description="Aggregate size from mass conservation (Eq. 8)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="Length" quantity="Length" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="t_star" valueReference="22" description="Reduced time t v_ref/d0" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedTime" quantity="ReducedTime" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="n_star" valueReference="23" description="Number density in 1/d0^3" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedNumberDensity" quantity="ReducedNumberDensity" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="T_star" valueReference="24" description="Temperature in m0 v_ref^2" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedTemperature" quantity="ReducedTemperature" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="dq2_star" valueReference="25" description="Charge variance in q_ref^2" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="d_star" valueReference="26" description="Aggregate size in d0" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedLength" quantity="ReducedLength" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="m_star" valueReference="27" description="Aggregate mass in monomer masses m0 (mean number of monomers per aggregate)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedMass" quantity="ReducedMass" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(n_star)" valueReference="28" description="Time derivative of the continuous state n_star (Eq. 5), per second" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="ReducedNumberDensityRate" quantity="ReducedNumberDensityRate" unit="1/s" derivative="24"/>
    </ScalarVariable>
    <ScalarVariable name="der(T_star)" valueReference="29" description="Time derivative of the continuous state T_star (Eq. 6), per second" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="ReducedTemperatureRate" quantity="ReducedTemperatureRate" unit="1/s" derivative="25"/>
    </ScalarVariable>
    <ScalarVariable name="der(dq2_star)" valueReference="30" description="Time derivative of the continuous state dq2_star (Eq. 7), per second" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="ReducedChargeVarianceRate" quantity="ReducedChargeVarianceRate" unit="1/s" derivative="26"/>
    </ScalarVariable>
    <ScalarVariable name="enskog" valueReference="31" description="Enskog contact value chi(phi) on the collision rates; on is not available with variant = table" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Enskog" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="heating" valueReference="32" description="Granular heating per monomer mass (stirring, vibration): white-noise forcing of every monomer; an aggregate&apos;s centre of mass gains heating*m0 per second whatever its size" causality="input" variability="continuous">
      <Real declaredType="SpecificPower" quantity="SpecificPower" unit="W/kg" min="0" max="1000000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="charge_relaxation" valueReference="33" description="Rate at which charges leak to the surroundings: dq/dt = -rate q" causality="input" variability="continuous">
      <Real declaredType="Rate" quantity="Rate" unit="1/s" min="0" max="1000000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dilution" valueReference="34" description="Volume strain rate (dV/dt)/V: positive expands (n falls as exp(-rate t)), negative compresses" causality="input" variability="continuous">
      <Real declaredType="VolumeStrainRate" quantity="VolumeStrainRate" unit="1/s" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="monomer_source" valueReference="35" description="Fresh neutral monomers inserted per volume and time, at temperature T_source_star" causality="input" variability="continuous">
      <Real declaredType="VolumetricRate" quantity="VolumetricRate" unit="1/(m3.s)" min="0" max="1e40" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T_source_star" valueReference="36" description="Temperature of the monomers the source inserts, in m0 v_ref^2" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="ReducedTemperature" quantity="ReducedTemperature" unit="1" min="0" max="1000000" start="0.3333333333333333"/>
    </ScalarVariable>
    <ScalarVariable name="dq2_0_star" valueReference="37" description="Initial charge variance in q_ref^2 (0: neutral start)" causality="parameter" variability="fixed" initial="exact">
      <Real declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1" min="0" max="1000000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="monomer_mass_density" valueReference="38" description="Mass of all monomers (free or in aggregates) per volume" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="MassDensity" quantity="MassDensity" unit="kg/m3"/>
    </ScalarVariable>
    <ScalarVariable name="aggregation_rate" valueReference="39" description="Aggregates lost to sticking collisions per volume and time (-dn/dt without dilution and source)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="VolumetricRate" quantity="VolumetricRate" unit="1/(m3.s)"/>
    </ScalarVariable>
    <ScalarVariable name="collision_rate" valueReference="40" description="Pair collisions (bouncing and sticking) per volume and time" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="VolumetricRate" quantity="VolumetricRate" unit="1/(m3.s)"/>
    </ScalarVariable>
    <ScalarVariable name="dissipation_rate" valueReference="41" description="Kinetic energy dissipated by collisions per volume and time" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="PowerDensity" quantity="PowerDensity" unit="W/m3"/>
    </ScalarVariable>
    <ScalarVariable name="monomer_density_star" valueReference="42" description="Total monomer number density (free or in aggregates) in 1/d0^3; n0* = 6 phi/pi without source and dilution" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedNumberDensity" quantity="ReducedNumberDensity" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(monomer_density_star)" valueReference="43" description="Time derivative of the total monomer density: monomer_source - dilution times it (reduced, per second)" causality="local" variability="continuous" initial="calculated">
      <Real declaredType="ReducedNumberDensityRate" quantity="ReducedNumberDensityRate" unit="1/s" derivative="43"/>
    </ScalarVariable>
    <ScalarVariable name="B_finite" valueReference="44" description="Bjerrum number over the aggregates that do not span the box (MD; kinetic: B)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="BjerrumNumber" quantity="BjerrumNumber" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="dq2_finite_star" valueReference="45" description="Charge variance in q_ref^2 over the aggregates that do not span the box (MD; kinetic: dq2_star)" causality="output" variability="continuous" initial="calculated">
      <Real declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="n_above_monomer_density" valueReference="46" description="True while n_star exceeds the monomer density (m_star &lt; 1: aggregates lighter than a monomer), which Table I&apos;s printed g1 &lt; 0 below B = 0.978 causes in the table variant; not aggregation. Never true in integrals" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="contact_duration" valueReference="47" description="Finite duration of the Hertz contacts on the collision rates (a pair in contact starts no new collision); on is not available with variant = table" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ContactDuration" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="integrator" valueReference="48" description="Method of the co-simulation integrator (not used in Model Exchange)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Integrator" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="oblique_contacts" valueReference="49" description="Centrifugal force of oblique impacts in the restitutive loss (soft oblique contacts lose less than the head-on law); on is not available with variant = table or restitution = series" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ObliqueContacts" start="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="18" dependencies="24"/>
      <Unknown index="19" dependencies="25"/>
      <Unknown index="20" dependencies="26"/>
      <Unknown index="21" dependencies="24 25 26 43"/>
      <Unknown index="22" dependencies="24 43"/>
      <Unknown index="23"/>
      <Unknown index="24" dependencies="24"/>
      <Unknown index="25" dependencies="25"/>
      <Unknown index="26" dependencies="26"/>
      <Unknown index="27" dependencies="24 43"/>
      <Unknown index="28" dependencies="24 43"/>
      <Unknown index="39" dependencies="43"/>
      <Unknown index="40" dependencies="24 25 26 43"/>
      <Unknown index="41" dependencies="24 25 26 43"/>
      <Unknown index="42" dependencies="24 25 26 43"/>
      <Unknown index="43" dependencies="43"/>
      <Unknown index="45" dependencies="24 25 26 43"/>
      <Unknown index="46" dependencies="24 25 26 43"/>
      <Unknown index="47" dependencies="24 43"/>
    </Outputs>
    <Derivatives>
      <Unknown index="29" dependencies="24 25 26 43 35 36"/>
      <Unknown index="30" dependencies="24 25 26 43 33 35 36"/>
      <Unknown index="31" dependencies="24 25 26 43 34 36"/>
      <Unknown index="44" dependencies="43 35 36"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
