#!/usr/bin/env bash
# Makes an SROS2 keystore with openssl, laid out as `ros2 security create_keystore` and
# `create_enclave` lay it out, for srgnav_node and the peers it talks to:
#   launch_scripts/make_keystore.sh KEYSTORE
# - one CA (ECDSA P-256) as identity and permissions CA;
# - governance (enclaves/governance.p7s): no unauthenticated participants, join access control,
#   read and write access control on every topic; discovery, liveliness and every submessage
#   encrypted (metadata protection, which covers the data submessages and so their payloads),
#   whole RTPS messages signed. Payload-only protection (data_protection_kind) is NONE: between
#   two RustDDS 0.15.1 participants it fails to decrypt ("ring ... Unspecified"), measured here;
#   the submessage encryption above already keeps the payloads secret;
# - enclaves, each with its identity (cert.pem, key.pem) and signed permissions:
#     /srgnav/srgnav_node  subscribes to target, detections, pose, map and map_updates; publishes its outputs
#     /srgnav/world        publishes target, detections, pose, map and map_updates (a robot's stack, the mock
#                          world); subscribes to the node's outputs
#     /srgnav/observer     subscribes to the node's outputs only (a dashboard, RViz): it may
#                          not give a target nor feed detections
# Run the node with ROS_SECURITY_ENABLE=true ROS_SECURITY_KEYSTORE=KEYSTORE
# ROS_SECURITY_STRATEGY=Enforce and `--ros-args --enclave /srgnav/srgnav_node` (srgnav_node
# built with `--features sros2`).
set -euo pipefail
keystore=${1:?usage: make_keystore.sh KEYSTORE}
mkdir -p "$keystore"/{public,private,enclaves}
cd "$keystore"
days=3650
openssl ecparam -name prime256v1 -out private/ec_parameters.pem
openssl req -x509 -newkey ec:private/ec_parameters.pem -nodes -keyout private/ca.key.pem -out public/ca.cert.pem \
  -days $days -subj "/CN=srgnav_ca" 2> /dev/null
cp public/ca.cert.pem public/identity_ca.cert.pem
cp public/ca.cert.pem public/permissions_ca.cert.pem

sign() { # $1: unsigned XML, $2: signed output
  openssl smime -sign -text -in "$1" -out "$2" -signer public/ca.cert.pem -inkey private/ca.key.pem
}

cat > enclaves/governance.xml <<'XML'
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
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign enclaves/governance.xml enclaves/governance.p7s

topics() { # topic names, one <topic> each
  for t in "$@"; do printf '          <topic>%s</topic>\n' "$t"; done
}

# the node's outputs, and what every ROS participant publishes and reads
outputs=(rt/goal_pose "rt/srgnav/*" rt/diagnostics rt/bond)
common=(ros_discovery_info rt/rosout rt/parameter_events)
# simulated time: every node reads it, a simulator (the world) publishes it
clock=rt/clock
inputs=(rt/target rt/detections rt/pose rt/map rt/map_updates rt/tf rt/tf_static rt/label_info)
# actions: goal, result and cancel services (rq/.../_action/*, rr/...) and the feedback and status
# topics (rt/.../_action/*); the node serves find_object, and calls Nav2's navigate_to_pose
find_object=find_object/_action/*
navigate=navigate_to_pose/_action/*
# parameter services: requests on rq/<node>/..., replies on rr/<node>/...; each participant
# serves its own nodes' (any name: a stack has many nodes), only the world may call the node's
serve_own=(--subscribe "rq/*" --publish "rr/*")
call_node=(--publish "rq/srgnav/*" --subscribe "rr/srgnav/*")

enclave() { # $1: enclave name; then: --publish TOPIC... --subscribe TOPIC...
  local name=$1 dir=enclaves${1}
  shift
  local publish=() subscribe=() into=publish
  for arg in "$@"; do
    case $arg in
      --publish) into=publish ;;
      --subscribe) into=subscribe ;;
      *) if [ $into = publish ]; then publish+=("$arg"); else subscribe+=("$arg"); fi ;;
    esac
  done
  mkdir -p "$dir"
  openssl req -newkey ec:private/ec_parameters.pem -nodes -keyout "$dir/key.pem" -out "$dir/request.pem" \
    -subj "/CN=${name//\//\\/}" 2> /dev/null
  openssl x509 -req -in "$dir/request.pem" -CA public/ca.cert.pem -CAkey private/ca.key.pem -CAcreateserial \
    -days $days -out "$dir/cert.pem" 2> /dev/null
  rm "$dir/request.pem"
  cat > "$dir/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2100-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
$(topics "${publish[@]}")
          </topics>
        </publish>
        <subscribe>
          <topics>
$(topics "${subscribe[@]}")
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
  cp enclaves/governance.p7s public/identity_ca.cert.pem public/permissions_ca.cert.pem "$dir/"
}

enclave /srgnav/srgnav_node --publish "${outputs[@]}" "${common[@]}" "rr/srgnav/*" "rr/$find_object" "rt/$find_object" "rq/$navigate" \
  --subscribe "${inputs[@]}" "${common[@]}" "rq/srgnav/*" $clock "rq/$find_object" "rr/$navigate" "rt/$navigate"
# the robot's stack: the detector, localisation, Nav2 (serving navigate_to_pose) and whoever
# starts tasks (calling find_object)
enclave /srgnav/world --publish "${inputs[@]}" "${common[@]}" $clock "rq/$find_object" "rr/$navigate" "rt/$navigate" \
  --subscribe "${outputs[@]}" "${common[@]}" $clock "rr/$find_object" "rt/$find_object" "rq/$navigate" \
  "${serve_own[@]}" "${call_node[@]}"
enclave /srgnav/observer --publish "${common[@]}" --subscribe "${outputs[@]}" "${common[@]}" $clock "rt/$find_object" "${serve_own[@]}"
echo "keystore $keystore: enclaves /srgnav/srgnav_node, /srgnav/world, /srgnav/observer"
