"""The packaged shared library is portable and small: it needs no glibc symbol version above
GLIBC_2.17, exports exactly the FMI 2.0 and FMI 3.0 APIs (one library serves both; docs/fmi.md
"FMI 3.0"), links only glibc's own libraries, carries no symbol
table or debug info, and is at most 3 MB (docs/fmi.md, "Portable binary"). The ELF is read here
with the standard library only (no readelf needed)."""

import struct
import zipfile

import pytest

from conftest import fmu_path

MAX_GLIBC = (2, 17)
MAX_BYTES = 3_000_000  # 3 MB as the issue writes it (decimal; 3 MiB would allow 3 145 728)

# The 44 functions of the FMI 2.0 standard (common, Model Exchange, Co-Simulation).
FMI2_API = set(
    """
    fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
    fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate
    fmi2Reset fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal
    fmi2SetInteger fmi2SetBoolean fmi2SetString fmi2GetFMUstate fmi2SetFMUstate
    fmi2FreeFMUstate fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
    fmi2GetDirectionalDerivative
    fmi2EnterEventMode fmi2NewDiscreteStates fmi2EnterContinuousTimeMode
    fmi2CompletedIntegratorStep fmi2SetTime fmi2SetContinuousStates fmi2GetDerivatives
    fmi2GetEventIndicators fmi2GetContinuousStates fmi2GetNominalsOfContinuousStates
    fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep
    fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus
    fmi2GetStringStatus
    """.split()
)
assert len(FMI2_API) == 44

# The 75 functions of the FMI 3.0 standard (fmi3FunctionTypes.h: common, Model Exchange,
# Co-Simulation, Scheduled Execution).
FMI3_API = set(
    """
    fmi3GetVersion fmi3SetDebugLogging fmi3InstantiateModelExchange fmi3InstantiateCoSimulation
    fmi3InstantiateScheduledExecution fmi3FreeInstance fmi3EnterInitializationMode
    fmi3ExitInitializationMode fmi3EnterEventMode fmi3Terminate fmi3Reset
    fmi3GetFloat32 fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16 fmi3GetUInt16
    fmi3GetInt32 fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString
    fmi3GetBinary fmi3GetClock fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8 fmi3SetUInt8
    fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32 fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64
    fmi3SetBoolean fmi3SetString fmi3SetBinary fmi3SetClock
    fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies
    fmi3GetFMUState fmi3SetFMUState fmi3FreeFMUState fmi3SerializedFMUStateSize
    fmi3SerializeFMUState fmi3DeserializeFMUState
    fmi3GetDirectionalDerivative fmi3GetAdjointDerivative
    fmi3EnterConfigurationMode fmi3ExitConfigurationMode
    fmi3GetIntervalDecimal fmi3GetIntervalFraction fmi3GetShiftDecimal fmi3GetShiftFraction
    fmi3SetIntervalDecimal fmi3SetIntervalFraction fmi3SetShiftDecimal fmi3SetShiftFraction
    fmi3EvaluateDiscreteStates fmi3UpdateDiscreteStates
    fmi3EnterContinuousTimeMode fmi3CompletedIntegratorStep fmi3SetTime fmi3SetContinuousStates
    fmi3GetContinuousStateDerivatives fmi3GetEventIndicators fmi3GetContinuousStates
    fmi3GetNominalsOfContinuousStates fmi3GetNumberOfEventIndicators
    fmi3GetNumberOfContinuousStates
    fmi3EnterStepMode fmi3GetOutputDerivatives fmi3DoStep
    fmi3ActivateModelPartition
    """.split()
)
assert len(FMI3_API) == 75

# What a glibc system provides (glibc 2.17 still had libpthread, libdl and librt apart).
GLIBC_LIBRARIES = {
    "libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1",
    "ld-linux-x86-64.so.2",
}

SHT_DYNSYM, SHT_DYNAMIC, SHT_SYMTAB = 11, 6, 2
SHT_GNU_VERNEED = 0x6FFFFFFE
DT_NEEDED = 1


class Elf:
    """The parts of a little-endian ELF64 shared library this test needs."""

    def __init__(self, data):
        assert data[:4] == b"\x7fELF", "not an ELF file"
        assert data[4] == 2 and data[5] == 1, "not a little-endian ELF64 file"
        self.data = data
        shoff, = struct.unpack_from("<Q", data, 0x28)
        shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
        self.sections = []
        for i in range(shnum):
            name, kind, _flags, _addr, offset, size, link, info, _align, entsize = (
                struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * shentsize)
            )
            self.sections.append(
                dict(name=name, kind=kind, offset=offset, size=size, link=link, info=info,
                     entsize=entsize)
            )
        names = self.sections[shstrndx]
        for s in self.sections:
            s["name"] = self._string(names, s["name"])

    def _string(self, strtab, index):
        start = strtab["offset"] + index
        return self.data[start:self.data.index(b"\0", start)].decode()

    def of_kind(self, kind):
        return [s for s in self.sections if s["kind"] == kind]

    def exported(self):
        """Names of the defined global or weak dynamic symbols."""
        names = []
        for dynsym in self.of_kind(SHT_DYNSYM):
            strtab = self.sections[dynsym["link"]]
            for k in range(dynsym["size"] // 24):
                name, info, _other, shndx = struct.unpack_from(
                    "<IBBH", self.data, dynsym["offset"] + 24 * k
                )
                if shndx != 0 and (info >> 4) in (1, 2) and name:
                    names.append(self._string(strtab, name))
        return names

    def required_versions(self):
        """(library, version) pairs the dynamic linker must find (SHT_GNU_verneed)."""
        out = []
        for verneed in self.of_kind(SHT_GNU_VERNEED):
            strtab = self.sections[verneed["link"]]
            at = verneed["offset"]
            for _ in range(verneed["info"]):
                _version, count, file, aux, nxt = struct.unpack_from("<HHIII", self.data, at)
                library = self._string(strtab, file)
                a = at + aux
                for _ in range(count):
                    _hash, _flags, _other, name, anext = struct.unpack_from(
                        "<IHHII", self.data, a
                    )
                    out.append((library, self._string(strtab, name)))
                    a += anext
                at += nxt
        return out

    def needed(self):
        out = []
        for dynamic in self.of_kind(SHT_DYNAMIC):
            strtab = self.sections[dynamic["link"]]
            for k in range(dynamic["size"] // 16):
                tag, value = struct.unpack_from("<qQ", self.data, dynamic["offset"] + 16 * k)
                if tag == DT_NEEDED:
                    out.append(self._string(strtab, value))
        return out


def glibc_version(name):
    return tuple(int(x) for x in name[len("GLIBC_"):].split("."))


@pytest.fixture(params=[("ChargedGasKinetic", "linux64"), ("ChargedGasMD", "linux64"),
                        ("ChargedGasKinetic3", "x86_64-linux"), ("ChargedGasMD3", "x86_64-linux")])
def library(request):
    fmu, platform = request.param
    identifier = fmu.removesuffix("3")
    with zipfile.ZipFile(fmu_path(fmu)) as z:
        data = z.read(f"binaries/{platform}/{identifier}.so")
    return fmu, data


def test_no_glibc_symbol_version_above_2_17(library):
    name, data = library
    versions = Elf(data).required_versions()
    glibc = [v for _, v in versions if v.startswith("GLIBC_") and v[6:7].isdigit()]
    assert glibc, f"{name}: no GLIBC version requirement found (the reader is broken)"
    newest = max(glibc, key=glibc_version)
    print(f"{name}: {len(data)} bytes, newest glibc symbol version {newest}")
    too_new = sorted({v for v in glibc if glibc_version(v) > MAX_GLIBC})
    assert not too_new, f"{name} needs {too_new} (> GLIBC_2.17)"
    assert all(lib in GLIBC_LIBRARIES for lib, _ in versions), versions


def test_exports_exactly_the_fmi2_and_fmi3_apis(library):
    name, data = library
    exported = set(Elf(data).exported())
    assert "fmi2Instantiate" in exported, f"{name}: the reader found no fmi2 symbol"
    assert exported - FMI2_API - FMI3_API == set(), f"{name} exports more than FMI 2.0 and 3.0"
    assert FMI2_API - exported == set(), f"{name} lacks FMI 2.0 functions"
    assert FMI3_API - exported == set(), f"{name} lacks FMI 3.0 functions"


def test_links_only_glibc_and_is_stripped_and_small(library):
    name, data = library
    elf = Elf(data)
    assert set(elf.needed()) <= GLIBC_LIBRARIES, elf.needed()
    assert not elf.of_kind(SHT_SYMTAB), f"{name}: symbol table not stripped"
    debug = [s["name"] for s in elf.sections if s["name"].startswith(".debug")]
    assert not debug, f"{name}: debug sections {debug}"
    assert len(data) <= MAX_BYTES, f"{name}: {len(data)} bytes > 3 MB"
