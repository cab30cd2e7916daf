#!/usr/bin/env bash
# Creates the DDS-Security material for a secure Berth run (OMG DDS-Security 1.1 builtin plugins:
# PKI-DH authentication, AES-GCM-GMAC crypto, Access-Permissions access control):
#
#   launch_scripts/make_security.sh OUT_DIR [--force]
#
#   OUT_DIR/ca.key.pem, ca.cert.pem      one CA (EC prime256v1), identity CA and permissions CA
#   OUT_DIR/governance.xml, .p7s          every domain: authentication required, discovery,
#                                         liveliness, metadata and data encrypted, RTPS signed,
#                                         read and write access control on every topic
#   OUT_DIR/<node>/key.pem, cert.pem      identity of berth_sim, berth_perception, berth_mppi,
#                                         berth_record, berth_play, berth_test, berth_operator
#                                         (subject CN=<node>)
#   OUT_DIR/<node>/permissions.xml, .p7s  what the node may publish/subscribe (default DENY)
#
# The .p7s files are the XML documents signed with `openssl smime` by the CA; Fast DDS reads
# those. A participant loads them when BERTH_SECURITY_DIR=OUT_DIR is set (components/common,
# security.hpp). Idempotent: an existing complete OUT_DIR is kept unless --force.
set -euo pipefail

usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
out="" force=0
while [ $# -gt 0 ]; do
  case "$1" in
    --force) force=1; shift ;;
    -h|--help) usage ;;
    -*) echo "make_security.sh: unknown option '$1'" >&2; usage ;;
    *) [ -z "$out" ] || usage; out=$1; shift ;;
  esac
done
[ -n "$out" ] || usage
command -v openssl >/dev/null || { echo "make_security.sh: openssl is missing (apt-get install openssl)" >&2; exit 1; }

NODES=(berth_sim berth_perception berth_mppi berth_record berth_play berth_test berth_operator)
mkdir -p "$out"
out=$(cd "$out" && pwd)
# Complete = the last identity's permissions exist (material made before an identity was added is remade).
if [ "$force" -eq 0 ] && [ -f "$out/governance.p7s" ] && [ -f "$out/${NODES[-1]}/permissions.p7s" ]; then
  echo "[berth] security material in $out is complete (use --force to recreate)" >&2
  exit 0
fi

# Topics every node may write: its ROS 2 graph announcement (no rt/ prefix) and diagnostics.
COMMON_PUB=(ros_discovery_info rt/diagnostics rt/rosout)
pub_topics() {
  case "$1" in
    berth_sim) echo rt/clock rt/scan rt/odom rt/tf rt/tf_static rt/episode rt/thruster_status ;;
    berth_perception) echo "rt/dock/*" ;;
    berth_mppi) echo rt/cmd_thrust "rt/mppi/*" ;;
    berth_record) echo "" ;;
    # berth_play replays a bag: everything but the safety-critical actuation topic.
    berth_play) echo rt/clock rt/scan rt/odom rt/tf rt/tf_static rt/episode rt/thruster_status "rt/dock/*" "rt/mppi/*" ;;
    # The test identity: authenticated, may read everything, may write only its own namespace
    # and the emergency stop.
    berth_test) echo "rt/berth_test/*" rt/estop ;;
    # A person's station (ros2 topic pub, a button node): the emergency stop only. berth_mppi and
    # berth_sim, which obey it, subscribe (every identity may subscribe to every topic).
    berth_operator) echo rt/estop ;;
  esac
}

umask 077
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# ---- CA -----------------------------------------------------------------------------------
cat >"$tmp/ca.cnf" <<'EOF'
[req]
distinguished_name = dn
prompt = no
[dn]
CN = Berth CA
[v3_ca]
basicConstraints = critical, CA:true
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
EOF
openssl ecparam -name prime256v1 -genkey -noout -out "$out/ca.key.pem" 2>/dev/null
openssl req -x509 -new -key "$out/ca.key.pem" -sha256 -days 3650 -config "$tmp/ca.cnf" -extensions v3_ca \
  -out "$out/ca.cert.pem"

# ---- governance ---------------------------------------------------------------------------
cat >"$out/governance.xml" <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign() { openssl smime -sign -text -in "$1" -out "$2" -signer "$out/ca.cert.pem" -inkey "$out/ca.key.pem"; }
sign "$out/governance.xml" "$out/governance.p7s"

# ---- identities and permissions -----------------------------------------------------------
cat >"$tmp/node.ext" <<'EOF'
basicConstraints = critical, CA:false
keyUsage = critical, digitalSignature, keyAgreement
EOF
for node in "${NODES[@]}"; do
  d=$out/$node
  mkdir -p "$d"
  openssl ecparam -name prime256v1 -genkey -noout -out "$d/key.pem" 2>/dev/null
  openssl req -new -key "$d/key.pem" -subj "/CN=$node" -out "$tmp/$node.csr"
  openssl x509 -req -in "$tmp/$node.csr" -CA "$out/ca.cert.pem" -CAkey "$out/ca.key.pem" -CAcreateserial \
    -CAserial "$tmp/ca.srl" -days 3650 -sha256 -extfile "$tmp/node.ext" -out "$d/cert.pem" 2>/dev/null
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${node}_grant">
      <subject_name>CN=$node</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish><topics>
EOF
    read -r -a extra <<<"$(pub_topics "$node")"
    for t in "${COMMON_PUB[@]}" "${extra[@]}"; do echo "          <topic>$t</topic>"; done
    cat <<EOF
        </topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$d/permissions.xml"
  sign "$d/permissions.xml" "$d/permissions.p7s"
done
# Keys stay private (umask 077); certificates, governance and permissions are world-readable.
chmod 644 "$out"/ca.cert.pem "$out"/governance.* "$out"/*/cert.pem "$out"/*/permissions.*
chmod 755 "$out" "$out"/*/
echo "[berth] DDS-Security material for ${NODES[*]} in $out" >&2
