<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ChargedGasMD" instantiationToken="{81bcadf2-dff4-4388-8ced-c037e69715bc}" description="3-D molecular dynamics of a charged, aggregating granular gas (Singh &amp; Mazza): Hertz contacts, collisional charging, particle-mesh Coulomb, cluster analysis" author="the chargedgas developers" version="0.1.0" copyright="Copyright 2026 the chargedgas developers" license="MIT OR Apache-2.0" generationTool="chargedgas 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="ChargedGasMD" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="true" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="true" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64Type name="VolumeFraction" description="Fraction of the volume filled by monomers" quantity="VolumeFraction" unit="1"/>
    <Float64Type name="CoulombStrength" description="Dimensionless Coulomb strength k_e q_ref^2/(m0 v_ref^2 d0)" quantity="CoulombStrength" unit="1"/>
    <Float64Type name="ContactStrength" description="Dimensionless strength of the Hertz contact (elastic or dissipative)" quantity="ContactStrength" unit="1"/>
    <Float64Type name="ChargeExchangeCoefficient" description="Charge exchanged per collision in q_ref per v_ref^eta" quantity="ChargeExchangeCoefficient" unit="1"/>
    <Float64Type name="Exponent" description="A power-law exponent" quantity="Exponent" unit="1"/>
    <Float64Type name="ReducedTemperature" description="Granular temperature in units of m0 v_ref^2" quantity="ReducedTemperature" unit="1"/>
    <Float64Type name="Length" description="Length (SI)" quantity="Length" unit="m"/>
    <Float64Type name="Mass" description="Mass (SI)" quantity="Mass" unit="kg"/>
    <Float64Type name="Velocity" description="Velocity (SI)" quantity="Velocity" unit="m/s"/>
    <Float64Type name="ReducedForceError" description="RMS force error in units of K q_rms^2/d0^2 (the force between two r.m.s. charges one diameter apart)" quantity="ReducedForceError" unit="1"/>
    <Float64Type name="ReducedTime" description="Time in units of t_ref = d0/v_ref" quantity="ReducedTime" unit="1"/>
    <Float64Type name="ReducedLength" description="Length in units of the monomer diameter d0" quantity="ReducedLength" unit="1"/>
    <Float64Type name="ElectricCharge" description="Charge (SI)" quantity="ElectricCharge" unit="C"/>
    <Float64Type name="Time" description="Time (SI)" quantity="Time" unit="s"/>
    <Float64Type name="NumberDensity" description="Number per volume (SI)" quantity="NumberDensity" unit="1/m3"/>
    <Float64Type name="Energy" description="Energy (SI); the granular temperature is an energy" quantity="Energy" unit="J"/>
    <Float64Type name="ElectricChargeVariance" description="Variance of a charge (SI)" quantity="ElectricChargeVariance" unit="C2"/>
    <Float64Type name="BjerrumNumber" description="Ratio of the Coulomb energy of two aggregates at contact to their thermal energy" quantity="BjerrumNumber" unit="1"/>
    <Float64Type name="ReducedNumberDensity" description="Number density in units of 1/d0^3" quantity="ReducedNumberDensity" unit="1"/>
    <Float64Type name="ReducedChargeVariance" description="Charge variance in units of q_ref^2" quantity="ReducedChargeVariance" unit="1"/>
    <Float64Type name="FractalDimension" description="Mass-radius exponent of aggregates (m ~ R_g^D_f)" quantity="FractalDimension" unit="1"/>
    <Float64Type name="MachNumber" description="Speed of a flow over the thermal speed" quantity="MachNumber" unit="1"/>
    <Float64Type name="ReducedMass" description="Mass in units of the monomer mass m0" quantity="ReducedMass" unit="1"/>
    <Float64Type name="MassRatio" description="A ratio of two cluster masses" quantity="MassRatio" unit="1"/>
    <Float64Type name="CoefficientOfDetermination" description="Squared correlation coefficient of a fit, 0 to 1" quantity="CoefficientOfDetermination" unit="1"/>
    <Float64Type name="SpecificPower" description="Power per unit mass (SI)" quantity="SpecificPower" unit="W/kg"/>
    <Float64Type name="Rate" description="Rate per second (SI)" quantity="Rate" unit="1/s"/>
    <Float64Type name="VolumeStrainRate" description="Relative rate of change of the volume, (dV/dt)/V (SI)" quantity="VolumeStrainRate" unit="1/s"/>
    <Float64Type name="VolumetricRate" description="Events per volume and time (SI)" quantity="VolumetricRate" unit="1/(m3.s)"/>
    <Float64Type name="MassDensity" description="Mass per volume (SI)" quantity="MassDensity" unit="kg/m3"/>
    <Float64Type name="PowerDensity" description="Power per volume (SI)" quantity="PowerDensity" unit="W/m3"/>
    <Float64Type name="Count" description="A number of aggregates or of monomers" quantity="Count" unit="1"/>
    <Float64Type name="ReducedCharge" description="Charge in units of q_ref" quantity="ReducedCharge" unit="1"/>
    <EnumerationType name="CoulombSolver">
      <Item name="mesh" value="1" description="Particle-mesh Ewald: B-spline mesh with the optimal influence function, O(N log N)"/>
      <Item name="ewald" value="2" description="Plain Ewald summation, O(N^1.5): the reference solver"/>
    </EnumerationType>
    <EnumerationType name="AggregateRule">
      <Item name="bound" value="1" description="Monomers in contact whose two-body energy (relative kinetic + Hertz + Coulomb) is negative: pairs that stay together"/>
      <Item name="distance" value="2" description="The paper&apos;s rule: every pair whose centres are at most cluster_cutoff apart, colliding or not"/>
    </EnumerationType>
    <EnumerationType name="FractalFit">
      <Item name="radius_on_mass" value="1" description="Regress log R_g on log m, D_f = 1/slope (m exact, the scatter sits in R_g)"/>
      <Item name="mass_on_radius" value="2" description="Regress log m on log R_g, D_f = slope (biased low by r^2 for random aggregates)"/>
      <Item name="reduced_major_axis" value="3" description="Geometric-mean regression, symmetric (biased low by |r| for random aggregates)"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Calls into the FMU and their arguments (debug logging)"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors: the rejected call, the variable, its value and what is valid"/>
    <Category name="logStatusPending" description="Progress of long fmi2DoStep calls (a line every few seconds; on unless disabled)"/>
    <Category name="logAll" description="Everything"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.478" stepSize="0.00478"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000000" description="Simulation time" causality="independent" variability="continuous" declaredType="Time" quantity="Time" unit="s"/>
    <Float64 name="phi" valueReference="0" description="Monomer filling fraction" causality="parameter" variability="fixed" initial="exact" declaredType="VolumeFraction" quantity="VolumeFraction" unit="1" min="1e-12" max="0.5" start="0.076"/>
    <Float64 name="K" valueReference="1" description="Coulomb strength K = k_e q_ref^2/(m0 v_ref^2 d0); 0 switches Coulomb off" causality="parameter" variability="fixed" initial="exact" declaredType="CoulombStrength" quantity="CoulombStrength" unit="1" min="0" max="1000000" start="1"/>
    <Float64 name="E" valueReference="2" description="Elastic strength of the Hertz contact (reduced)" causality="parameter" variability="fixed" initial="exact" declaredType="ContactStrength" quantity="ContactStrength" unit="1" min="1e-6" max="1000000000000" start="278"/>
    <Float64 name="D" valueReference="3" description="Dissipative strength of the contact (reduced); 0 is elastic" causality="parameter" variability="fixed" initial="exact" declaredType="ContactStrength" quantity="ContactStrength" unit="1" min="0" max="1000000000000" start="27.8"/>
    <Float64 name="C_dq" valueReference="4" description="Charge-exchange coefficient (q_ref per v_ref^eta)" causality="parameter" variability="fixed" initial="exact" declaredType="ChargeExchangeCoefficient" quantity="ChargeExchangeCoefficient" unit="1" min="0" max="1000000" start="0.01"/>
    <Float64 name="eta" valueReference="5" description="Charge-exchange exponent: dq = C_dq |v.n|^eta" causality="parameter" variability="fixed" initial="exact" declaredType="Exponent" quantity="Exponent" unit="1" min="0" max="10" start="0.8"/>
    <Float64 name="T0_star" valueReference="6" description="Initial temperature in m0 v_ref^2 (1/3 means &lt;v^2&gt; = v_ref^2)" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedTemperature" quantity="ReducedTemperature" unit="1" min="1e-6" max="1000000" start="0.3333333333333333"/>
    <Float64 name="d0" valueReference="7" description="Monomer diameter (length scale)" causality="parameter" variability="fixed" initial="exact" declaredType="Length" quantity="Length" unit="m" min="1e-9" max="1000" start="0.00478"/>
    <Float64 name="m0" valueReference="8" description="Monomer mass (mass scale)" causality="parameter" variability="fixed" initial="exact" declaredType="Mass" quantity="Mass" unit="kg" min="1e-27" max="1000000000" start="0.000152"/>
    <Float64 name="v_ref" valueReference="9" description="Reference velocity (velocity scale)" causality="parameter" variability="fixed" initial="exact" declaredType="Velocity" quantity="Velocity" unit="m/s" min="1e-9" max="100000000" start="1"/>
    <Int32 name="N" valueReference="10" description="Number of monomers; the box edge follows from N and phi" causality="parameter" variability="fixed" initial="exact" min="2" max="2000000" start="2000"/>
    <Int32 name="seed" valueReference="11" description="Seed of the start state and of the random charge-exchange signs" causality="parameter" variability="fixed" initial="exact" min="0" start="1"/>
    <Float64 name="coulomb_accuracy" valueReference="12" description="Target RMS Coulomb force error in units of K q_rms^2/d0^2 (the force between two r.m.s. charges one diameter apart; for unit charges LAMMPS&apos; kspace accuracy)" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedForceError" quantity="ReducedForceError" unit="1" min="1e-10" max="0.01" start="3e-5"/>
    <Float64 name="dt_star" valueReference="13" description="MD time step in d0/v_ref; 0 = adaptive (follows the fastest possible contact, lands on each communication point), else a fixed step &gt;= 1e-6" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedTime" quantity="ReducedTime" unit="1" min="0" start="0"/>
    <Int32 name="threads" valueReference="14" description="Size of this instance&apos;s own thread pool (results do not depend on it)" causality="parameter" variability="fixed" initial="exact" min="1" max="1024" start="1"/>
    <Float64 name="cluster_cutoff" valueReference="15" description="Monomers whose centres are at most this far apart (in d0) share a cluster" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedLength" quantity="ReducedLength" unit="1" min="0.001" start="1"/>
    <Float64 name="flow_cell" valueReference="16" description="Edge of the cells (in d0) over which the local advective velocity is averaged" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedLength" quantity="ReducedLength" unit="1" min="0.03125" start="10"/>
    <Int32 name="min_fit_mass" valueReference="17" description="Smallest cluster (monomers) in the fractal-dimension fit" causality="parameter" variability="fixed" initial="exact" min="2" start="10"/>
    <Float64 name="q_ref" valueReference="18" description="Charge scale q_ref = sqrt(K m0 v_ref^2 d0 / k_e) (0 when K = 0)" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="ElectricCharge" quantity="ElectricCharge" unit="C"/>
    <Float64 name="t_ref" valueReference="19" description="Time scale d0/v_ref" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="Time" quantity="Time" unit="s"/>
    <Float64 name="L" valueReference="20" description="Box edge L = d0 (N pi/(6 phi))^(1/3)" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="Length" quantity="Length" unit="m"/>
    <Float64 name="dt_used" valueReference="21" description="MD time step in use" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="Time" quantity="Time" unit="s"/>
    <Float64 name="n" valueReference="22" description="Number density of aggregates" causality="output" variability="continuous" initial="calculated" declaredType="NumberDensity" quantity="NumberDensity" unit="1/m3"/>
    <Float64 name="T" valueReference="23" description="Granular temperature of aggregates" causality="output" variability="continuous" initial="calculated" declaredType="Energy" quantity="Energy" unit="J"/>
    <Float64 name="dq2" valueReference="24" description="Charge variance of aggregates &lt;dq^2&gt;" causality="output" variability="continuous" initial="calculated" declaredType="ElectricChargeVariance" quantity="ElectricChargeVariance" unit="C2"/>
    <Float64 name="B" valueReference="25" description="Bjerrum number k_e &lt;dq^2&gt;/(T d)" causality="output" variability="continuous" initial="calculated" declaredType="BjerrumNumber" quantity="BjerrumNumber" unit="1"/>
    <Float64 name="d" valueReference="26" description="Aggregate size from mass conservation (Eq. 8)" causality="output" variability="continuous" initial="calculated" declaredType="Length" quantity="Length" unit="m"/>
    <Float64 name="t_star" valueReference="27" description="Reduced time t v_ref/d0" causality="output" variability="continuous" initial="calculated" declaredType="ReducedTime" quantity="ReducedTime" unit="1"/>
    <Float64 name="n_star" valueReference="28" description="Number density in 1/d0^3" causality="output" variability="continuous" initial="calculated" declaredType="ReducedNumberDensity" quantity="ReducedNumberDensity" unit="1"/>
    <Float64 name="T_star" valueReference="29" description="Temperature in m0 v_ref^2" causality="output" variability="continuous" initial="calculated" declaredType="ReducedTemperature" quantity="ReducedTemperature" unit="1"/>
    <Float64 name="dq2_star" valueReference="30" description="Charge variance in q_ref^2" causality="output" variability="continuous" initial="calculated" declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1"/>
    <Float64 name="d_star" valueReference="31" description="Aggregate size in d0" causality="output" variability="continuous" initial="calculated" declaredType="ReducedLength" quantity="ReducedLength" unit="1"/>
    <Int32 name="N_agg" valueReference="32" description="Number of aggregates (monomers count)" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="largest_cluster" valueReference="33" description="Monomers in the largest aggregate" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="D_f" valueReference="34" description="Fractal dimension: slope of log m on log R_g over clusters &gt;= min_fit_mass (0 when fewer than 3 such clusters)" causality="output" variability="continuous" initial="calculated" declaredType="FractalDimension" quantity="FractalDimension" unit="1"/>
    <Float64 name="D_f_error" valueReference="35" description="Standard error of D_f (0 when D_f is undefined)" causality="output" variability="continuous" initial="calculated" declaredType="FractalDimension" quantity="FractalDimension" unit="1"/>
    <Int32 name="D_f_clusters" valueReference="36" description="Clusters used in the D_f fit (0: D_f undefined)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="Ma" valueReference="37" description="Mach number of the local advective flow &lt;V^2&gt;^(1/2)/v_T" causality="output" variability="continuous" initial="calculated" declaredType="MachNumber" quantity="MachNumber" unit="1"/>
    <Int32 name="collisions" valueReference="38" description="Contacts begun so far (each exchanges charge once); saturates at 2^31-1" causality="output" variability="discrete" initial="calculated"/>
    <Enumeration name="coulomb_solver" valueReference="39" description="Periodic Coulomb solver: mesh (particle-mesh Ewald, default) or ewald (plain Ewald, the reference)" causality="parameter" variability="fixed" initial="exact" declaredType="CoulombSolver" start="1"/>
    <Int32 name="mts_interval" valueReference="40" description="Multiple time stepping: long-range Coulomb force every k steps; 0 = automatic k, 1 = off" causality="parameter" variability="fixed" initial="exact" min="0" max="64" start="0"/>
    <Float64 name="m_star" valueReference="41" description="Aggregate mass in monomer masses m0 (mean number of monomers per aggregate)" causality="output" variability="continuous" initial="calculated" declaredType="ReducedMass" quantity="ReducedMass" unit="1"/>
    <Enumeration name="aggregate_rule" valueReference="42" description="Which monomers form an aggregate: bound (pairs in contact with negative two-body energy, default) or distance (every pair within cluster_cutoff, the paper&apos;s rule)" causality="parameter" variability="fixed" initial="exact" declaredType="AggregateRule" start="1"/>
    <Enumeration name="D_f_fit" valueReference="43" description="Regression behind D_f: radius_on_mass (default), mass_on_radius (the output before issue 11) or reduced_major_axis" causality="parameter" variability="fixed" initial="exact" declaredType="FractalFit" start="1"/>
    <Float64 name="min_fit_mass_range" valueReference="44" description="Least ratio m_max/m_min of the fitted clusters&apos; masses for which D_f is defined" causality="parameter" variability="fixed" initial="exact" declaredType="MassRatio" quantity="MassRatio" unit="1" min="1" start="10"/>
    <Float64 name="D_f_r2" valueReference="45" description="Squared correlation of log m and log R_g over the fitted clusters (0 when D_f is undefined)" causality="output" variability="continuous" initial="calculated" declaredType="CoefficientOfDetermination" quantity="CoefficientOfDetermination" unit="1"/>
    <Int32 name="D_f_mass_min" valueReference="46" description="Smallest cluster mass in the D_f fit, or of the eligible clusters when their mass range is too narrow (0 when fewer than 3 are eligible)" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="D_f_mass_max" valueReference="47" description="Largest cluster mass in the D_f fit, or of the eligible clusters when their mass range is too narrow (0 when fewer than 3 are eligible)" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="D_f_defined" valueReference="48" description="1 when D_f is defined (at least 3 clusters &gt;= min_fit_mass spanning min_fit_mass_range in mass), else 0 and D_f = 0" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="percolating_clusters" valueReference="49" description="Aggregates that wrap around the periodic box (0: none percolates)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="Ma_noise_floor" valueReference="50" description="Ma of a gas with no flow at all, sqrt(N_occupied_cells/N_agg): Ma measures flow only well above it" causality="output" variability="continuous" initial="calculated" declaredType="MachNumber" quantity="MachNumber" unit="1"/>
    <Float64 name="heating" valueReference="51" description="Granular heating per monomer mass (stirring, vibration): white-noise forcing of every monomer; an aggregate&apos;s centre of mass gains heating*m0 per second whatever its size" causality="input" variability="continuous" declaredType="SpecificPower" quantity="SpecificPower" unit="W/kg" min="0" max="1000000000000" start="0"/>
    <Float64 name="charge_relaxation" valueReference="52" description="Rate at which charges leak to the surroundings: dq/dt = -rate q" causality="input" variability="continuous" declaredType="Rate" quantity="Rate" unit="1/s" min="0" max="1000000000000" start="0"/>
    <Float64 name="dilution" valueReference="53" description="Volume strain rate (dV/dt)/V: positive expands (n falls as exp(-rate t)), negative compresses" causality="input" variability="continuous" declaredType="VolumeStrainRate" quantity="VolumeStrainRate" unit="1/s" min="-1000000000000" max="1000000000000" start="0"/>
    <Float64 name="monomer_source" valueReference="54" description="Fresh neutral monomers inserted per volume and time, at temperature T_source_star" causality="input" variability="continuous" declaredType="VolumetricRate" quantity="VolumetricRate" unit="1/(m3.s)" min="0" max="1e40" start="0"/>
    <Float64 name="T_source_star" valueReference="55" description="Temperature of the monomers the source inserts, in m0 v_ref^2" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedTemperature" quantity="ReducedTemperature" unit="1" min="0" max="1000000" start="0.3333333333333333"/>
    <Float64 name="dq2_0_star" valueReference="56" description="Initial charge variance in q_ref^2 (0: neutral start)" causality="parameter" variability="fixed" initial="exact" declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1" min="0" max="1000000000000" start="0"/>
    <Float64 name="monomer_mass_density" valueReference="57" description="Mass of all monomers (free or in aggregates) per volume" causality="output" variability="continuous" initial="calculated" declaredType="MassDensity" quantity="MassDensity" unit="kg/m3"/>
    <Float64 name="aggregation_rate" valueReference="58" description="Aggregates lost to sticking collisions per volume and time (-dn/dt without dilution and source)" causality="output" variability="continuous" initial="calculated" declaredType="VolumetricRate" quantity="VolumetricRate" unit="1/(m3.s)"/>
    <Float64 name="collision_rate" valueReference="59" description="Pair collisions (bouncing and sticking) per volume and time" causality="output" variability="continuous" initial="calculated" declaredType="VolumetricRate" quantity="VolumetricRate" unit="1/(m3.s)"/>
    <Float64 name="dissipation_rate" valueReference="60" description="Kinetic energy dissipated by collisions per volume and time" causality="output" variability="continuous" initial="calculated" declaredType="PowerDensity" quantity="PowerDensity" unit="W/m3"/>
    <Float64 name="B_finite" valueReference="61" description="Bjerrum number over the aggregates that do not span the box (MD; kinetic: B)" causality="output" variability="continuous" initial="calculated" declaredType="BjerrumNumber" quantity="BjerrumNumber" unit="1"/>
    <Float64 name="dq2_finite_star" valueReference="62" description="Charge variance in q_ref^2 over the aggregates that do not span the box (MD; kinetic: dq2_star)" causality="output" variability="continuous" initial="calculated" declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1"/>
    <UInt64 name="size_bins" valueReference="63" description="Number of aggregate-size bins of the size_bin_* arrays: bin b holds the aggregates of 2^b &lt;= m &lt; 2^(b+1) monomers, the last bin also every larger one" causality="structuralParameter" variability="fixed" initial="exact" min="1" max="64" start="16"/>
    <Float64 name="size_bin_lower_mass" valueReference="64" description="Smallest aggregate mass of each size bin in m0 (monomers): 2^b" causality="calculatedParameter" variability="fixed" initial="calculated" declaredType="ReducedMass" quantity="ReducedMass" unit="1"><Dimension valueReference="63"/></Float64>
    <Float64 name="size_bin_count" valueReference="65" description="Aggregates per size bin (sums to N_agg)" causality="output" variability="continuous" initial="calculated" declaredType="Count" quantity="Count" unit="1"><Dimension valueReference="63"/></Float64>
    <Float64 name="size_bin_monomers" valueReference="66" description="Monomers in the aggregates of each size bin (sums to N)" causality="output" variability="continuous" initial="calculated" declaredType="Count" quantity="Count" unit="1"><Dimension valueReference="63"/></Float64>
    <Float64 name="size_bin_q_star" valueReference="67" description="Mean net charge of the aggregates of each size bin in q_ref (0 for an empty bin)" causality="output" variability="continuous" initial="calculated" declaredType="ReducedCharge" quantity="ReducedCharge" unit="1"><Dimension valueReference="63"/></Float64>
    <Float64 name="size_bin_q" valueReference="68" description="Mean net charge of the aggregates of each size bin (0 for an empty bin)" causality="output" variability="continuous" initial="calculated" declaredType="ElectricCharge" quantity="ElectricCharge" unit="C"><Dimension valueReference="63"/></Float64>
    <Float64 name="size_bin_q2_star" valueReference="69" description="Mean squared net charge of the aggregates of each size bin in q_ref^2 (0 for an empty bin)" causality="output" variability="continuous" initial="calculated" declaredType="ReducedChargeVariance" quantity="ReducedChargeVariance" unit="1"><Dimension valueReference="63"/></Float64>
    <Float64 name="size_bin_q2" valueReference="70" description="Mean squared net charge of the aggregates of each size bin (0 for an empty bin)" causality="output" variability="continuous" initial="calculated" declaredType="ElectricChargeVariance" quantity="ElectricChargeVariance" unit="C2"><Dimension valueReference="63"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="22" dependencies=""/>
    <Output valueReference="23" dependencies=""/>
    <Output valueReference="24" dependencies=""/>
    <Output valueReference="25" dependencies=""/>
    <Output valueReference="26" dependencies=""/>
    <Output valueReference="27" dependencies=""/>
    <Output valueReference="28" dependencies=""/>
    <Output valueReference="29" dependencies=""/>
    <Output valueReference="30" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <Output valueReference="34" dependencies=""/>
    <Output valueReference="35" dependencies=""/>
    <Output valueReference="36" dependencies=""/>
    <Output valueReference="37" dependencies=""/>
    <Output valueReference="38" dependencies=""/>
    <Output valueReference="41" dependencies=""/>
    <Output valueReference="45" dependencies=""/>
    <Output valueReference="46" dependencies=""/>
    <Output valueReference="47" dependencies=""/>
    <Output valueReference="48" dependencies=""/>
    <Output valueReference="49" dependencies=""/>
    <Output valueReference="50" dependencies=""/>
    <Output valueReference="57" dependencies=""/>
    <Output valueReference="58" dependencies=""/>
    <Output valueReference="59" dependencies=""/>
    <Output valueReference="60" dependencies=""/>
    <Output valueReference="61" dependencies=""/>
    <Output valueReference="62" dependencies=""/>
    <Output valueReference="65" dependencies=""/>
    <Output valueReference="66" dependencies=""/>
    <Output valueReference="67" dependencies=""/>
    <Output valueReference="68" dependencies=""/>
    <Output valueReference="69" dependencies=""/>
    <Output valueReference="70" dependencies=""/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <InitialUnknown valueReference="28"/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31"/>
    <InitialUnknown valueReference="32"/>
    <InitialUnknown valueReference="33"/>
    <InitialUnknown valueReference="34"/>
    <InitialUnknown valueReference="35"/>
    <InitialUnknown valueReference="36"/>
    <InitialUnknown valueReference="37"/>
    <InitialUnknown valueReference="38"/>
    <InitialUnknown valueReference="41"/>
    <InitialUnknown valueReference="45"/>
    <InitialUnknown valueReference="46"/>
    <InitialUnknown valueReference="47"/>
    <InitialUnknown valueReference="48"/>
    <InitialUnknown valueReference="49"/>
    <InitialUnknown valueReference="50"/>
    <InitialUnknown valueReference="57"/>
    <InitialUnknown valueReference="58"/>
    <InitialUnknown valueReference="59"/>
    <InitialUnknown valueReference="60"/>
    <InitialUnknown valueReference="61"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="64"/>
    <InitialUnknown valueReference="65"/>
    <InitialUnknown valueReference="66"/>
    <InitialUnknown valueReference="67"/>
    <InitialUnknown valueReference="68"/>
    <InitialUnknown valueReference="69"/>
    <InitialUnknown valueReference="70"/>
  </ModelStructure>
</fmiModelDescription>
