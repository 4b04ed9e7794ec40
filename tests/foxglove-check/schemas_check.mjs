// Independent check of solver/foxglove/foxglove_schemas.idl with Foxglove's own packages (a ctest, see
// tests/cli/CMakeLists.txt; run through schemas_check.sh):
//   node schemas_check.mjs FOXGLOVE_SCHEMAS_IDL
// 1. Foxglove's OMG IDL parser (@foxglove/omgidl-parser, what Foxglove reads `omgidl` schemas with) parses
//    the file, and @foxglove/omgidl-serialization makes a MessageReader for every struct in it.
// 2. Every foxglove:: struct and enum in it is the one @foxglove/schemas defines (the definitions Foxglove's
//    panels are written against): the same fields in the same order, each with the same type, enum and
//    array-ness (sequence, or fixed length); the enums with the same enumerators and values. A field that is
//    missing, renamed, reordered or retyped would decode as something the 3D, image or log panel cannot read.
// 3. Every type vpsc's derived channels use is there, and std_msgs::msg::String is { string data; }.
// Exit 0 and a last line "schemas-check: OK" on success; exit 1 with every difference otherwise.
import { readFileSync } from "node:fs";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
// (.js: the package has no "exports" map, and an ES module import needs the file name.)
import foxgloveInternal from "@foxglove/schemas/internal.js";

const { foxgloveMessageSchemas, foxgloveEnumSchemas } = foxgloveInternal;

const [idlPath] = process.argv.slice(2);
if (!idlPath) {
  console.error("usage: node schemas_check.mjs FOXGLOVE_SCHEMAS_IDL");
  process.exit(2);
}
const problems = [];
const fail = (msg) => {
  console.error(`schemas-check: FAILED: ${msg}`);
  process.exit(1);
};

// 1. Foxglove's parser and a reader for every struct.
let definitions;
try {
  definitions = parseIDL(readFileSync(idlPath, "utf8"));
} catch (e) {
  // (The parser's message goes on to list every token it expected: its first lines say where and what.)
  fail(`${idlPath}: Foxglove's OMG IDL parser refuses it: ${e.message.split("\n").slice(0, 6).join("\n")}`);
}
const byName = new Map(definitions.map((d) => [d.name, d]));
const structs = definitions.filter((d) => d.aggregatedKind === "struct");
for (const s of structs) {
  try {
    new MessageReader(s.name, definitions);
  } catch (e) {
    problems.push(`${s.name}: Foxglove's MessageReader refuses it: ${e.message}`);
  }
}

// 2. Foxglove's definitions: the message schemas, and the nested ones only reachable through a field
// (Timestamp, which the OMG IDL schemas call Time).
const idlName = (foxgloveName) => `foxglove::${foxgloveName === "Timestamp" ? "Time" : foxgloveName}`;
const foxgloveStructs = new Map();
const collect = (schema) => {
  if (foxgloveStructs.has(idlName(schema.name))) return;
  foxgloveStructs.set(idlName(schema.name), schema);
  for (const f of schema.fields) if (f.type.type === "nested") collect(f.type.schema);
};
for (const schema of Object.values(foxgloveMessageSchemas)) collect(schema);

// What Foxglove's parser makes of the field Foxglove's definition describes.
const primitiveIdl = {
  string: "string",
  boolean: "bool",
  float64: "float64",
  int32: "int32",
  uint32: "uint32",
};
function expectedField(f) {
  const out = { name: f.name, isArray: f.array !== undefined, arrayLengths: undefined, enumType: undefined };
  switch (f.type.type) {
    case "primitive":
      if (f.type.name === "bytes") {
        if (f.array !== undefined) {
          throw new Error(`${f.name}: an array of bytes (not in the OMG IDL subset)`);
        }
        Object.assign(out, { type: "uint8", isArray: true });
      } else {
        if (!(f.type.name in primitiveIdl)) {
          throw new Error(`${f.name}: primitive ${f.type.name} not mapped here`);
        }
        out.type = primitiveIdl[f.type.name];
      }
      break;
    case "nested":
      out.type = idlName(f.type.schema.name);
      break;
    case "enum":
      Object.assign(out, { type: "uint32", enumType: idlName(f.type.enum.name) });
      break;
  }
  if (typeof f.array === "number") out.arrayLengths = [f.array];
  return out;
}
const describe = (f) =>
  `${f.name}: ${f.enumType ? `enum ${f.enumType}` : f.type}` +
  (f.arrayLengths ? `[${f.arrayLengths.join("][")}]` : f.isArray ? " sequence" : "");
function actualField(d) {
  return {
    name: d.name,
    type: d.type,
    isArray: d.isArray === true,
    arrayLengths: d.arrayLengths,
    enumType: d.enumType,
  };
}

let compared = 0;
for (const s of structs.filter((d) => d.name.startsWith("foxglove::"))) {
  const schema = foxgloveStructs.get(s.name);
  if (!schema) {
    problems.push(`${s.name}: @foxglove/schemas defines no such message`);
    continue;
  }
  const expected = schema.fields.map(expectedField).map(describe);
  const actual = s.definitions.filter((d) => !d.isConstant).map(actualField).map(describe);
  const n = Math.max(expected.length, actual.length);
  for (let i = 0; i < n; ++i) {
    if (expected[i] !== actual[i]) {
      problems.push(
        `${s.name} field ${i}: Foxglove's is ${expected[i] ?? "(none)"}; ` +
          `${idlPath} has ${actual[i] ?? "(none)"}`,
      );
    }
  }
  ++compared;
}

const enums = definitions.filter(
  (d) =>
    d.aggregatedKind === "module" &&
    d.name.startsWith("foxglove::") &&
    d.definitions.every((c) => c.isConstant),
);
for (const e of enums) {
  const short = e.name.slice("foxglove::".length);
  const schema = foxgloveEnumSchemas[short];
  if (!schema) {
    problems.push(`${e.name}: @foxglove/schemas defines no such enum`);
    continue;
  }
  const expected = schema.values.map((v) => `${v.name} = ${v.value}`).join(", ");
  const actual = e.definitions.map((c) => `${c.name} = ${c.value}`).join(", ");
  if (expected !== actual) {
    problems.push(`${e.name}: Foxglove's is {${expected}}; ${idlPath} has {${actual}}`);
  }
  ++compared;
}

// 3. The types the derived channels publish or nest (solver/foxglove/foxglove_messages.hpp).
const required = [
  "Time", "Duration", "Vector3", "Point3", "Quaternion", "Pose", "Color", "FrameTransform", "FrameTransforms",
  "ArrowPrimitive", "CubePrimitive", "SpherePrimitive", "CylinderPrimitive", "LineType", "LinePrimitive",
  "TriangleListPrimitive", "TextPrimitive", "ModelPrimitive", "KeyValuePair", "SceneEntity",
  "SceneEntityDeletionType", "SceneEntityDeletion", "SceneUpdate", "CompressedImage", "CameraCalibration",
  "LogLevel", "Log",
];
for (const name of required) {
  if (!byName.has(`foxglove::${name}`)) problems.push(`foxglove::${name} is missing`);
}
const str = byName.get("std_msgs::msg::String");
const strFields = str ? str.definitions.map(actualField).map(describe).join("; ") : "(missing)";
if (strFields !== "data: string") {
  problems.push(`std_msgs::msg::String: expected { string data; }, has ${strFields}`);
}

if (problems.length) fail(`${problems.length} difference(s):\n  ${problems.join("\n  ")}`);
console.log(
  `${idlPath}: Foxglove's parser reads all ${structs.length} structs; ` +
    `${compared} foxglove types match @foxglove/schemas`,
);
console.log("schemas-check: OK");
